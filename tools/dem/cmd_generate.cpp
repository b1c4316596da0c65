#include "cmd_generate.hpp"

#include <cstdio>
#include <filesystem>
#include <numbers>

#include "dem/scene/toml_reader.hpp"
#include "dem/specimen/generate.hpp"

namespace dem::cli {

int cmd_generate(const std::string& spec_file, const std::string& out_file, int threads,
                 bool overwrite) {
  specimen::GenerateSpec spec = specimen::read_generate_spec(spec_file);
  spec.threads = threads;
  if (std::filesystem::exists(out_file) && !overwrite)
    throw scene::InputError(out_file + ": exists; choose another --out or pass --overwrite");
  const specimen::GenerateResult r = specimen::generate(spec, stdout);
  specimen::write_specimen(out_file, spec, r);
  std::printf(
      "specimen %s: %zu spheres, void ratio %.4f (target %.4f +- %.4f%s), coordination "
      "%.3f,\n  radius %.5g m (nominal %.5g), height %.5g m (nominal %.5g), mean stress %.4g Pa, "
      "radial %.4g Pa, platen %.4g Pa at %.4g Pa applied;\n  expansion friction %.4f after %zu "
      "trials; %.1f s placement + %.1f s expansion\n",
      out_file.c_str(), r.centres.size(), r.void_ratio, spec.void_ratio, spec.tolerance,
      r.reached ? "" : ", NOT REACHED", r.coordination, r.radius, spec.domain.radius, r.height,
      spec.domain.height, r.mean_stress, r.radial_stress, r.platen_stress, spec.pressure,
      r.friction, r.trials.size(), r.placement_seconds, r.expansion_seconds);
  return r.reached ? 0 : 4;
}

}  // namespace dem::cli
