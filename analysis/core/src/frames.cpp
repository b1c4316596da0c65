#include "dem/analysis/frames.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace dem::analysis {

// ---- IdIndex --------------------------------------------------------------------------------

IdIndex::IdIndex(const dump::Frame& f) {
  const std::size_t n = f.particles();
  std::uint64_t max_id = 0;
  for (std::uint64_t id : f.id) max_id = std::max(max_id, id);
  const std::uint64_t dense_limit = 4 * static_cast<std::uint64_t>(n) + 1024;
  if (n > 0 && max_id < dense_limit) {
    dense_.assign(max_id + 1, -1);
    for (std::size_t i = 0; i < n; ++i) dense_[f.id[i]] = static_cast<std::int32_t>(i);
  } else {
    sparse_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) sparse_.emplace_back(f.id[i], static_cast<std::int32_t>(i));
    std::sort(sparse_.begin(), sparse_.end());
  }
}

std::int64_t IdIndex::find(std::uint64_t id) const {
  if (!dense_.empty()) return id < dense_.size() ? dense_[id] : -1;
  auto it = std::lower_bound(sparse_.begin(), sparse_.end(), std::make_pair(id, std::int32_t(-1)));
  return it != sparse_.end() && it->first == id ? it->second : -1;
}

// ---- FrameView ------------------------------------------------------------------------------

FrameView::FrameView(const dump::Frame& f) : f_(&f), index_(f) {
  if (f.wedge_angle > 0.0)
    sectors_ = static_cast<int>(std::lround(2.0 * std::numbers::pi / f.wedge_angle));
  const std::size_t nc = f.contacts(), np = f.particles();
  if (sectors_ > 0) {
    pw_.assign(np, 1.0);
    for (std::size_t i = 0; i < np; ++i)
      if (f.x[i] == 0.0 && f.y[i] == 0.0) pw_[i] = 1.0 / sectors_;
  }
  i1_.resize(nc), i2_.resize(nc);
  cw_.assign(nc, 1.0), e1_.assign(nc, 1.0), e2_.assign(nc, 1.0);
  std::int64_t bad = -1;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int64_t a = index_.find(f.c_id1[c]), b = index_.find(f.c_id2[c]);
    if (a < 0 || b < 0) {
      bad = static_cast<std::int64_t>(c);
      break;
    }
    i1_[c] = static_cast<std::int32_t>(a), i2_[c] = static_cast<std::int32_t>(b);
    if (sectors_ == 0) continue;
    const bool axis_a = pw_[a] < 1.0, axis_b = pw_[b] < 1.0;
    double w = 1.0;
    if (axis_a || axis_b)
      w = 1.0 / sectors_;
    else if (a == b && 2 * f.c_image[c] == sectors_)
      w = 0.5;
    cw_[c] = w;
    e1_[c] = axis_a ? w * sectors_ : w;
    e2_[c] = axis_b ? w * sectors_ : w;
  }
  if (bad >= 0) {
    const std::size_t c = static_cast<std::size_t>(bad);
    throw std::runtime_error("contact " + std::to_string(c) + " names particle id " +
                             std::to_string(index_.find(f.c_id1[c]) < 0 ? f.c_id1[c] : f.c_id2[c]) +
                             ", which the frame does not hold");
  }
}

// ---- platens and strain ---------------------------------------------------------------------

Platens find_platens(const dump::Frame& f) {
  Platens p;
  bool have_bottom = false, have_top = false;
  for (std::size_t w = 0; w < f.walls(); ++w) {
    const double nz = f.wall_nz[w];
    if (std::abs(std::abs(nz) - 1.0) > 1e-9) continue;
    if (nz > 0.0 && (!have_bottom || f.wall_pz[w] < p.bottom))
      p.bottom = f.wall_pz[w], have_bottom = true;
    if (nz < 0.0 && (!have_top || f.wall_pz[w] > p.top)) p.top = f.wall_pz[w], have_top = true;
  }
  p.found = have_bottom && have_top && p.top > p.bottom;
  return p;
}

std::pair<double, double> sphere_extent_z(const dump::Frame& f) {
  if (f.particles() == 0) return {0.0, 0.0};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < f.particles(); ++i) {
    lo = std::min(lo, f.z[i] - f.radius[i]);
    hi = std::max(hi, f.z[i] + f.radius[i]);
  }
  return {lo, hi};
}

std::pair<double, double> specimen_z_range(const dump::Frame& f) {
  const Platens p = find_platens(f);
  if (p.found) return {p.bottom, p.top};
  return sphere_extent_z(f);
}

AxialStrain AxialStrain::from_macro(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string header, row;
  if (!std::getline(in, header)) throw std::runtime_error(path + ": empty file");
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string t;
    while (std::getline(ss, t, ',')) out.push_back(t);
    return out;
  };
  const auto cols = split(header);
  int ch = -1, ce = -1, cs = -1;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (cols[i] == "height_m") ch = static_cast<int>(i);
    if (cols[i] == "axial_strain") ce = static_cast<int>(i);
    if (cols[i] == "step") cs = static_cast<int>(i);
  }
  if (ch < 0 || ce < 0)
    throw std::runtime_error(path + ": no height_m and axial_strain columns (not a macro.csv?)");
  if (!std::getline(in, row)) throw std::runtime_error(path + ": no data rows");
  const auto v = split(row);
  if (v.size() != cols.size())
    throw std::runtime_error(path + ": line 2 has " + std::to_string(v.size()) +
                             " fields, the header " + std::to_string(cols.size()));
  char* end = nullptr;
  const double h = std::strtod(v[ch].c_str(), &end);
  const double e = std::strtod(v[ce].c_str(), &end);
  if (!(h > 0.0) || !(e < 1.0))
    throw std::runtime_error(path + ": line 2: bad height_m or axial_strain");
  AxialStrain a;
  a.h0_ = h / (1.0 - e);
  a.source_ = path;
  if (cs >= 0) a.first_step_ = std::strtoll(v[cs].c_str(), nullptr, 10);
  return a;
}

double AxialStrain::of(const dump::Frame& f) {
  const Platens p = find_platens(f);
  if (!p.found) return std::numeric_limits<double>::quiet_NaN();
  if (h0_ <= 0.0) {
    h0_ = p.height();
    source_ = "first frame";
  }
  return (h0_ - p.height()) / h0_;
}

// ---- frame selection ------------------------------------------------------------------------

namespace {

bool parse_ll(const std::string& s, long long& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtoll(s.c_str(), &end, 10);
  return end == s.c_str() + s.size() && errno == 0;
}

}  // namespace

FrameSelection FrameSelection::parse(const std::string& spec) {
  FrameSelection sel;
  sel.text_ = spec;
  std::stringstream ss(spec);
  std::string tok;
  bool any = false;
  while (std::getline(ss, tok, ',')) {
    any = true;
    if (tok == "all") continue;
    Item it;
    it.text = tok;
    long long v = 0;
    if (tok == "first") {
      it.kind = Item::first;
    } else if (tok == "last") {
      it.kind = Item::last;
    } else if (tok.rfind("every=", 0) == 0) {
      if (!parse_ll(tok.substr(6), v) || v < 1)
        throw std::invalid_argument("frames '" + spec + "': '" + tok + "': every=N needs N >= 1");
      it.kind = Item::every, it.a = v;
    } else if (tok.rfind("step=", 0) == 0) {
      if (!parse_ll(tok.substr(5), v) || v < 0)
        throw std::invalid_argument("frames '" + spec + "': '" + tok +
                                    "': step=S needs a step number");
      it.kind = Item::step, it.a = v;
    } else if (tok.rfind("strain=", 0) == 0) {
      char* end = nullptr;
      const std::string s = tok.substr(7);
      it.e = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(it.e))
        throw std::invalid_argument("frames '" + spec + "': '" + tok +
                                    "': strain=E needs a number (0.062 for 6.2 %)");
      it.kind = Item::strain;
    } else if (auto dots = tok.find(".."); dots != std::string::npos) {
      long long b = 0;
      if (!parse_ll(tok.substr(0, dots), v) || !parse_ll(tok.substr(dots + 2), b))
        throw std::invalid_argument("frames '" + spec + "': '" + tok +
                                    "': a range is A..B (frame indices)");
      it.kind = Item::range, it.a = v, it.b = b;
    } else if (parse_ll(tok, v)) {
      it.kind = Item::index, it.a = v;
    } else {
      throw std::invalid_argument(
          "frames '" + spec + "': '" + tok +
          "' is not all, first, last, K, A..B, every=N, step=S or strain=E");
    }
    sel.items_.push_back(it);
  }
  if (!any) throw std::invalid_argument("frames: empty selection");
  sel.all_ = sel.items_.empty();
  return sel;
}

bool FrameSelection::needs_first_pass() const {
  for (const auto& it : items_) {
    if (it.kind == Item::step || it.kind == Item::strain) return true;
    if ((it.kind == Item::index && it.a < -1) || (it.kind == Item::range && (it.a < 0 || it.b < 0)))
      return true;
  }
  return false;
}

bool FrameSelection::selected(std::size_t index, bool is_last) const {
  if (all_) return true;
  const long long k = static_cast<long long>(index);
  for (const auto& it : items_) {
    switch (it.kind) {
      case Item::first:
        if (k == 0) return true;
        break;
      case Item::last:
        if (is_last) return true;
        break;
      case Item::index:
        if (it.a == k || (it.a == -1 && is_last)) return true;
        break;
      case Item::range:
        if (k >= it.a && k <= it.b) return true;
        break;
      case Item::every:
        if (k % it.a == 0) return true;
        break;
      default:
        break;
    }
  }
  return false;
}

std::vector<std::size_t> FrameSelection::resolve(const std::vector<std::uint64_t>& steps,
                                                 const std::vector<double>& strains) const {
  const long long n = static_cast<long long>(steps.size());
  std::vector<std::size_t> out;
  if (all_) {
    for (long long k = 0; k < n; ++k) out.push_back(static_cast<std::size_t>(k));
    return out;
  }
  auto wrap = [&](long long k) { return k < 0 ? k + n : k; };
  for (const auto& it : items_) {
    const std::size_t before = out.size();
    switch (it.kind) {
      case Item::first:
        if (n > 0) out.push_back(0);
        break;
      case Item::last:
        if (n > 0) out.push_back(static_cast<std::size_t>(n - 1));
        break;
      case Item::index: {
        const long long k = wrap(it.a);
        if (k >= 0 && k < n) out.push_back(static_cast<std::size_t>(k));
        break;
      }
      case Item::range:
        for (long long k = std::max(0LL, wrap(it.a)); k <= std::min(n - 1, wrap(it.b)); ++k)
          out.push_back(static_cast<std::size_t>(k));
        break;
      case Item::every:
        for (long long k = 0; k < n; k += it.a) out.push_back(static_cast<std::size_t>(k));
        break;
      case Item::step:
        for (long long k = 0; k < n; ++k)
          if (static_cast<long long>(steps[k]) == it.a) out.push_back(static_cast<std::size_t>(k));
        break;
      case Item::strain: {
        long long best = -1;
        for (long long k = 0; k < n && k < static_cast<long long>(strains.size()); ++k)
          if (std::isfinite(strains[k]) &&
              (best < 0 || std::abs(strains[k] - it.e) < std::abs(strains[best] - it.e)))
            best = k;
        if (best >= 0) out.push_back(static_cast<std::size_t>(best));
        break;
      }
    }
    if (out.size() == before)
      throw std::invalid_argument(
          "frames: '" + it.text + "' matches none of the " + std::to_string(n) + " frames" +
          (it.kind == Item::strain ? " (no platens: no axial strain)" : ""));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// ---- streaming ------------------------------------------------------------------------------

namespace {

void warn_torn(const std::string& what, std::size_t whole) {
  std::fflush(stdout);
  std::fprintf(stderr,
               "dem analyze: warning: %s\n  (the writer crashed or is still running; analysing the "
               "%zu whole frames before it)\n",
               what.c_str(), whole);
}

std::string context(const std::string& path, std::size_t index, const dump::Frame& f) {
  return path + ": frame " + std::to_string(index) + " (step " + std::to_string(f.step) + "): ";
}

}  // namespace

std::size_t for_each_frame(const std::string& path, const FrameSelection& sel, AxialStrain* strain,
                           const std::function<void(const dump::Frame&, std::size_t)>& fn) {
  auto call = [&](const dump::Frame& f, std::size_t index) {
    try {
      fn(f, index);
    } catch (const RegionError& e) {
      throw RegionError(context(path, index, f) + e.what());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(context(path, index, f) + e.what());
    } catch (const std::exception& e) {
      throw std::runtime_error(context(path, index, f) + e.what());
    }
  };
  dump::Reader reader;
  reader.open(path);
  std::size_t done = 0;
  if (sel.needs_first_pass()) {
    std::vector<std::uint64_t> steps;
    std::vector<double> strains;
    AxialStrain local = strain ? *strain : AxialStrain();
    dump::Frame f;
    try {
      // A frame before shearing (macro.csv's first row) has a strain by the definition, (H0 -
      // H) / H0, but strain=E does not mean it: it is no candidate there.
      const long long shear_from = local.first_step();
      while (reader.next(f)) {
        steps.push_back(f.step);
        const double e = local.of(f);
        strains.push_back(static_cast<long long>(f.step) < shear_from
                              ? std::numeric_limits<double>::quiet_NaN()
                              : e);
      }
    } catch (const dump::TornFrameError& e) {
      warn_torn(e.what(), steps.size());
    }
    const std::vector<std::size_t> want = sel.resolve(steps, strains);
    reader.close();
    reader.open(path);
    std::size_t index = 0, next = 0;
    while (next < want.size() && reader.next(f)) {
      if (strain) strain->of(f);  // sets H0 from the first frame as a full pass would
      if (index == want[next]) {
        call(f, index);
        ++done, ++next;
      }
      ++index;
    }
    return done;
  }
  // One pass, reading one frame ahead so that the last frame is known.
  dump::Frame cur, ahead;
  bool have = false;
  try {
    have = reader.next(cur);
  } catch (const dump::TornFrameError& e) {
    warn_torn(e.what(), 0);
    return 0;
  }
  std::size_t index = 0;
  while (have) {
    bool more = false;
    bool torn = false;
    try {
      more = reader.next(ahead);
    } catch (const dump::TornFrameError& e) {
      warn_torn(e.what(), index + 1);
      torn = true;
    }
    if (strain) strain->of(cur);
    if (sel.selected(index, !more)) {
      call(cur, index);
      ++done;
    }
    if (torn || !more) break;
    std::swap(cur, ahead);
    ++index;
  }
  return done;
}

}  // namespace dem::analysis
