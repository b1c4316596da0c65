// Reading the two frames of a dump, evaluating on a grid, writing the CSV.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dem/analysis/strain.hpp"

namespace dem::analysis::strain {

FrameRef parse_frame_ref(const std::string& s) {
  FrameRef r;
  r.text = s;
  if (s == "first") return r.by_index = true, r.value = 0, r;
  if (s == "last") return r.by_index = true, r.value = -1, r;
  const bool idx = !s.empty() && s[0] == '@';
  const std::string num = idx ? s.substr(1) : s;
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(num, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (num.empty() || used != num.size() || (!idx && v < 0))
    throw std::invalid_argument("frame '" + s +
                                "': expected a step number (120000), a frame index (@0, @-1 = "
                                "the last) or first / last");
  r.by_index = idx;
  r.value = v;
  return r;
}

FramePair read_frame_pair(const std::string& path, const FrameRef& from, const FrameRef& to) {
  FramePair out;
  FrameRef ref[2] = {from, to};
  if ((ref[0].by_index && ref[0].value < 0) || (ref[1].by_index && ref[1].value < 0)) {
    const dump::Summary sum = dump::summarize(path);
    for (auto& r : ref)
      if (r.by_index && r.value < 0) {
        r.value += std::int64_t(sum.frames);
        if (r.value < 0)
          throw std::invalid_argument(path + ": frame " + r.text + " does not exist (" +
                                      std::to_string(sum.frames) + " frames)");
      }
  }
  dump::Reader reader;
  reader.open(path);
  dump::Frame f;
  bool found[2] = {false, false};
  Snapshot* dest[2] = {&out.from, &out.to};
  std::vector<std::uint64_t> steps;
  for (std::size_t index = 0; !(found[0] && found[1]); ++index) {
    try {
      if (!reader.next(f)) break;
    } catch (const dump::TornFrameError& e) {
      out.warnings.push_back(std::string(e.what()) + " (ignored)");
      break;
    }
    steps.push_back(f.step);
    for (int k = 0; k < 2; ++k) {
      if (found[k]) continue;
      const bool hit = ref[k].by_index ? std::int64_t(index) == ref[k].value
                                       : f.step == std::uint64_t(ref[k].value);
      if (hit) *dest[k] = snapshot(f, index), found[k] = true;
    }
  }
  for (int k = 0; k < 2; ++k)
    if (!found[k]) {
      std::string list;
      for (std::size_t i = 0; i < steps.size(); ++i) {
        if (i == 12 && steps.size() > 16) {
          list.append(" ...");
          i = steps.size() - 3;
        }
        list.push_back(' ');
        list.append(std::to_string(steps[i]));
      }
      throw std::invalid_argument(path + ": no frame " + ref[k].text + " (" +
                                  std::to_string(steps.size()) + " frames, steps" + list + ")");
    }
  return out;
}

std::vector<PointResult> evaluate(const Field& field, const std::vector<Vec3>& points) {
  std::vector<PointResult> res(points.size());
  const bool del = field.has_delaunay();
  const long n = long(points.size());
#pragma omp parallel for schedule(dynamic, 8)
  for (long i = 0; i < n; ++i) {
    res[i].x = points[i];
    res[i].mls = field.mls(points[i]);
    if (del)
      res[i].del = field.delaunay(points[i]);
    else
      res[i].del.status = Status::not_computed;
  }
  return res;
}

namespace {

void put(std::string& line, double v) {
  char buf[32];
  if (std::isnan(v))
    std::snprintf(buf, sizeof buf, ",nan");
  else
    std::snprintf(buf, sizeof buf, ",%.10g", v);
  line += buf;
}

void header(std::string& h, const char* m, const char* count, const char* quality) {
  const auto col = [&](std::initializer_list<const char*> parts) {
    h.push_back(',');
    h.append(m);
    h.push_back('_');
    for (const char* s : parts) h.append(s);
  };
  col({"status"});
  col({count});
  col({quality});
  for (const char* a : {"x", "y", "z"})
    for (const char* b : {"x", "y", "z"}) col({"G_", a, b});
  for (const char* t : {"eps", "E"})
    for (const char* c : {"xx", "yy", "zz", "xy", "xz", "yz"}) col({t, "_", c});
  for (const char* t : {"eps", "E"})
    for (const char* c :
         {"rad", "circ", "z", "vol", "gamma_z_rad", "gamma_z_circ", "gamma_rad_circ"})
      col({t, "_", c});
  col({"J_minus_1"});
}

void values(std::string& line, const Estimate& e, const Vec3& x) {
  line.push_back(',');
  line.append(to_string(e.status));
  line.push_back(',');
  line.append(std::to_string(e.count));
  put(line, e.quality);
  const Measures m = measures(e.G, x);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) put(line, e.G(i, j));
  for (const Mat3* t : {&m.eps, &m.E})
    for (auto [i, j] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}})
      put(line, (*t)(i, j));
  for (const Cylindrical* c : {&m.cyl_eps, &m.cyl_E})
    for (double v :
         {c->rad, c->circ, c->z, c->vol, c->gamma_z_rad, c->gamma_z_circ, c->gamma_rad_circ})
      put(line, v);
  put(line, m.J_minus_1);
}

}  // namespace

void write_csv(const std::string& path, const std::vector<PointResult>& results) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::string h = "index,x,y,z,rho,phi_deg";
  header(h, "mls", "neighbours", "rcond");
  header(h, "del", "tetrahedra", "coverage");
  h += "\n";
  std::fputs(h.c_str(), f);
  std::string line;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const PointResult& r = results[i];
    line = std::to_string(i);
    put(line, r.x.x());
    put(line, r.x.y());
    put(line, r.x.z());
    const double rho = std::hypot(r.x.x(), r.x.y());
    put(line, rho);
    put(line, rho > 0.0 ? std::atan2(r.x.y(), r.x.x()) * 180.0 / std::numbers::pi : 0.0);
    values(line, r.mls, r.x);
    values(line, r.del, r.x);
    line += "\n";
    std::fputs(line.c_str(), f);
  }
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": write failed");
}

}  // namespace dem::analysis::strain
