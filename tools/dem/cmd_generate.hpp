// `dem generate SPEC --out FILE`: a specimen at a target void ratio (specimen/generate.hpp).
#pragma once
#include <string>

namespace dem::cli {

/// Returns 0, or 4 when the target void ratio was not reached within the trials (the best
/// specimen is written all the same, its header says NOT REACHED).
int cmd_generate(const std::string& spec_file, const std::string& out_file, int threads,
                 bool overwrite);

}  // namespace dem::cli
