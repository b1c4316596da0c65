// `dem info` and `dem export-vtk`: the subcommands that only read dump files. They
// depend on dem_dumpfile alone, not on the engine.
#pragma once
#include <string>

namespace dem::cli {

/// Prints a summary of a dump (frames, counts, step and time range, walls, torn tail).
/// Returns 0, or 1 with a message on stderr if the file is not a readable dump.
int cmd_info(const std::string& dump_path);
/// `dem info` on a checkpoint (its first bytes say which): the verified header.
bool is_checkpoint(const std::string& path);
int cmd_checkpoint_info(const std::string& path);

/// Writes ParaView files for every frame of a dump into out_dir: particles_<step>.vtp,
/// contacts_<step>.vtp and the collections particles.pvd and contacts.pvd. Refuses an
/// existing non-empty out_dir unless overwrite. Returns 0, or 1 with a message on stderr.
int cmd_export_vtk(const std::string& dump_path, const std::string& out_dir, bool overwrite);

}  // namespace dem::cli
