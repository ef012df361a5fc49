#include "fem/fe_tool.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "contact/distance2d.hpp"
#include "contact/laws.hpp"

namespace cc::fem {

using contact::Pose2;
using contact::SignedDistance;
using contact::Vec2;

namespace {

// smallest number of proximity queries worth a parallel region (a query costs 0.05-4 us, a fork/join
// about 1-2 us on the 2-core reference machine)
constexpr long kParallelMinQueries = 16;

void validate(const FeToolParams& p) {
  const auto bad = [](const char* field, double v, const char* range) {
    std::ostringstream s;
    s << "FeToolParams." << field << " = " << v << " is outside the allowed range " << range;
    throw std::invalid_argument(s.str());
  };
  if (!(p.cf >= 0.0) || !std::isfinite(p.cf)) bad("cf", p.cf, "[0, inf)");
  if (!(p.alpha_c > 0.0 && p.alpha_c < 4.0)) bad("alpha_c", p.alpha_c, "(0, 4)");
  if (!(p.damping_xi >= 0.0) || !std::isfinite(p.damping_xi)) bad("damping_xi", p.damping_xi, "[0, inf)");
  if (!(p.r_c >= 0.0) || !std::isfinite(p.r_c)) bad("r_c", p.r_c, "[0, inf) m");
  if (!(p.search_margin >= 0.0) || !std::isfinite(p.search_margin))
    bad("search_margin", p.search_margin, "[0, inf) m");
  if (!(p.cache_horizon >= 0.0) || !std::isfinite(p.cache_horizon))
    bad("cache_horizon", p.cache_horizon, "[0, inf) m");
  if (!(p.conductance >= 0.0 && p.conductance <= 1e12)) bad("conductance", p.conductance, "[0, 1e12] W/(m^2 K)");
  if (!(p.friction_to_tool >= 0.0 && p.friction_to_tool <= 1.0))
    bad("friction_to_tool", p.friction_to_tool, "[0, 1]");
  if (!(p.tool_heat_capacity > 0.0) || !std::isfinite(p.tool_heat_capacity))
    bad("tool_heat_capacity", p.tool_heat_capacity, "(0, inf) J/(m K) (3D: J/K)");
  if (!(p.tool_T0 > 0.0) || !std::isfinite(p.tool_T0)) bad("tool_T0", p.tool_T0, "(0, inf) K");
  if (!(p.half_width_m >= 0.0) || !std::isfinite(p.half_width_m)) bad("half_width_m", p.half_width_m, "[0, inf) m");
}

// The in-plane part of a vector, its z part, and a vector of the contact's space V (Vec2 or Vec3) from an
// in-plane one and a z; the tool's rotation is about z, so a pose turns the in-plane part only.
using contact::Vec3;
inline Vec2 planar(Vec2 a) { return a; }
inline Vec2 planar(Vec3 a) { return {a.x, a.y}; }
inline double z_of(Vec2) { return 0.0; }
inline double z_of(Vec3 a) { return a.z; }
template <class V> V spatial(Vec2 a, double z);
template <> inline Vec2 spatial<Vec2>(Vec2 a, double) { return a; }
template <> inline Vec3 spatial<Vec3>(Vec2 a, double z) { return {a.x, a.y, z}; }
template <class V> V dir_to_world(const Pose2& pose, V a) { return spatial<V>(pose.dir_to_world(planar(a)), z_of(a)); }
template <class V> V dir_to_local(const Pose2& pose, V a) { return spatial<V>(pose.dir_to_local(planar(a)), z_of(a)); }

}  // namespace

FeTool::FeTool(contact::ToolProfile profile, sph::RigidMotion motion, Pose2 reference,
               FeToolParams params)
    : profile_(std::move(profile)),
      motion_(motion),
      reference_(Pose2::make(reference.angle, reference.t)),
      params_(params),
      mesh_(std::make_unique<contact::FclProfileMesh>(profile_.polygon(), 0.0, params.half_width_m)) {
  validate(params_);
  T_tool_ = params_.tool_T0;
  set_time(0.0);
}

// pose at t: the rigid motion applied to the reference placement (exact, no increments)
void FeTool::set_time(double t) {
  t_ = t;
  Vec2 o;
  motion_.place(t, reference_.t.x, reference_.t.y, o.x, o.y);
  const Pose2 old = pose_;
  pose_ = Pose2::make(reference_.angle + motion_.angle(t), o);
  mesh_->set_pose(pose_);
  const auto& v = profile_.polygon().vertices();
  if (placed_) {  // distance-cache bound: largest displacement of a profile vertex
    double dmax = 0.0;
    for (const Vec2& xl : v) dmax = std::max(dmax, norm(pose_.to_world(xl) - old.to_world(xl)));
    travel_ += dmax;
  }
  box_lo_ = box_hi_ = pose_.to_world(v[0]);
  for (const Vec2& xl : v) {
    const Vec2 w = pose_.to_world(xl);
    box_lo_.x = std::min(box_lo_.x, w.x);
    box_lo_.y = std::min(box_lo_.y, w.y);
    box_hi_.x = std::max(box_hi_.x, w.x);
    box_hi_.y = std::max(box_hi_.y, w.y);
  }
  placed_ = true;
}

void FeTool::move_to(double t, sph::Particles& /*p*/) { set_time(t); }

void FeTool::velocity_at(double x, double y, double& vx, double& vy) const {
  motion_.velocity(t_, x, y, vx, vy);
}

std::vector<double> FeTool::outline_m() const {
  const auto& v = profile_.polygon().vertices();
  std::vector<double> out;
  out.reserve(2 * v.size());
  for (const Vec2& xl : v) {
    const Vec2 w = pose_.to_world(xl);
    out.push_back(w.x);
    out.push_back(w.y);
  }
  return out;
}

Vec2 FeTool::torque_centre() const {
  if (motion_.is_rotation()) return {motion_.center_x(), motion_.center_y()};
  return pose_.t;
}

void FeTool::ensure_size(std::size_t n) {
  if (htx_.size() == n) return;
  for (auto* a : {&htx_, &hty_, &pfx_, &pfy_}) a->assign(n, 0.0);
  for (auto* a : {&htz_, &pfz_, &qftz_}) {  // 3D only
    if (three_d_) a->assign(n, 0.0);
    else std::vector<double>().swap(*a);
  }
  for (auto* a : {&cqx_, &cqy_, &cqt_}) a->assign(n, 0.0);
  cqd_.assign(n, -std::numeric_limits<double>::infinity());  // no query yet: must query
  // compact per-query scratch: capacity n once, so a step never allocates
  for (auto* a : {&qftx_, &qfty_, &qpow_, &qint_, &qtq_, &qdist_, &qgap_, &qheat_tool_, &qheat_fric_, &qheat_part_})
    a->assign(n, 0.0);
  qstick_.assign(n, 0);
  query_.clear();
  query_.reserve(n);
  contacts_.clear();
  contacts_.reserve(n);
}

sph::Tool::StateArrays FeTool::save_state() const {
  StateArrays s{{"friction_history_x", htx_}, {"friction_history_y", hty_}};
  if (params_.heat) s.push_back({"tool_T_K", {T_tool_}});
  if (params_.half_width_m > 0.0) s.push_back({"friction_history_z", htz_});  // a 3D tool (empty before its first step)
  return s;
}

void FeTool::load_state(const StateArrays& s_in, std::size_t n_particles) {
  StateArrays s = s_in;
  std::vector<double> hz;  // a 3D tool's z history: the last array
  if (params_.half_width_m > 0.0) {
    if (s.empty() || s.back().first != "friction_history_z")
      throw std::invalid_argument("FE tool restart state: a 3D tool expects its friction_history_z array");
    hz = std::move(s.back().second);
    s.pop_back();
  }
  const std::size_t want = params_.heat ? 3 : 2;
  if (s.size() != want || s[0].first != "friction_history_x" || s[1].first != "friction_history_y" ||
      (params_.heat && (s[2].first != "tool_T_K" || s[2].second.size() != 1)))
    throw std::invalid_argument(params_.heat ? "FE tool restart state: expected the friction history arrays and the tool temperature"
                                             : "FE tool restart state: expected the friction history arrays");
  if (params_.heat) T_tool_ = s[2].second[0];
  // An empty history means the tool had not been called yet (sized on first use).
  const std::size_t n = s[0].second.size();
  if (s[1].second.size() != n || (n != 0 && n != n_particles))
    throw std::invalid_argument("FE tool restart state: friction history of " + std::to_string(n) +
                                " particles, the scene has " + std::to_string(n_particles));
  if (params_.half_width_m > 0.0 && hz.size() != n)
    throw std::invalid_argument("FE tool restart state: friction_history_z of " + std::to_string(hz.size()) +
                                " particles, expected " + std::to_string(n));
  if (n == 0) return;
  three_d_ = params_.half_width_m > 0.0;  // (a 3D tool restarts on the 3D particles it was saved with)
  ensure_size(n);
  htx_ = s[0].second;
  hty_ = s[1].second;
  if (three_d_) {
    htz_ = hz;
    std::fill(pfz_.begin(), pfz_.end(), 0.0);
  }
  std::fill(pfx_.begin(), pfx_.end(), 0.0);
  std::fill(pfy_.begin(), pfy_.end(), 0.0);
  // a particle with a stored tangential force was in contact at the saved step
  contacts_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (htx_[i] != 0.0 || hty_[i] != 0.0 || (three_d_ && htz_[i] != 0.0)) contacts_.push_back(static_cast<std::uint32_t>(i));
}

void FeTool::add_contribution(sph::Particles& p, double t, double dt) {
  if (!placed_ || t != t_) set_time(t);
  const std::size_t n = p.size();
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("FeTool: more than 2^32 - 1 particles");
  const bool three_d = !p.z.empty();
  if (three_d && !(params_.half_width_m > 0.0))
    throw std::invalid_argument("FeTool: 3D particles need a 3D tool (FeToolParams.half_width_m > 0)");
  if (three_d != three_d_) htx_.clear();  // (re)size for the particles' dimension
  three_d_ = three_d;
  ensure_size(n);
  const double min_dist = select_queries(p);
  forget_last_contacts();
  // Query and contact law, in parallel over the selected particles: entry k writes only particle
  // query_[k] and slot k, so any schedule gives the same result. Chunks of 2: a query costs
  // microseconds (FCL), and the selected particles cluster in index order.
  const long nq = static_cast<long>(query_.size());
#pragma omp parallel for schedule(dynamic, 2) if (nq >= kParallelMinQueries)
  for (long k = 0; k < nq; ++k) {
    if (three_d) contact_of_query<contact::Vec3>(p, static_cast<std::size_t>(k), t, dt);
    else contact_of_query<Vec2>(p, static_cast<std::size_t>(k), t, dt);
  }
  reduce_contacts(p, min_dist, dt);
}

// Step 1 (serial, index order): workpiece particles in the tool's box inflated by r_c + search_margin
// that the distance cache cannot rule out go into query_. Only they are queried; every other particle
// has no contact this step. Returns the smallest lower bound of the distance of those ruled out.
double FeTool::select_queries(const sph::Particles& p) {
  const std::size_t n = p.size();
  const double margin = params_.r_c + params_.search_margin;
  const Vec2 lo{box_lo_.x - margin, box_lo_.y - margin};
  const Vec2 hi{box_hi_.x + margin, box_hi_.y + margin};
  const auto wp = static_cast<std::uint8_t>(sph::Body::Workpiece);
  const bool cache = params_.distance_cache;
  const double skip_beyond = margin + params_.cache_horizon, travel = travel_;
  const double* X = p.x.data();
  const double* Y = p.y.data();
  const double* Z = three_d_ ? p.z.data() : nullptr;  // 3D: beside the prism (|z| > half width) is no contact
  const double zmax = params_.half_width_m;
  const std::uint8_t* B = p.body.data();
  double min_dist = std::numeric_limits<double>::infinity();
  query_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (B[i] != wp || X[i] < lo.x || X[i] > hi.x || Y[i] < lo.y || Y[i] > hi.y) continue;
    if (Z != nullptr && !(std::abs(Z[i]) <= zmax)) continue;
    if (cache) {
      const double lower = cqd_[i] - std::hypot(X[i] - cqx_[i], Y[i] - cqy_[i]) - (travel - cqt_[i]);
      if (lower > skip_beyond) {  // provably out of reach: no query, no contact
        min_dist = std::min(min_dist, lower);
        continue;
      }
    }
    query_.push_back(static_cast<std::uint32_t>(i));
  }
  return min_dist;
}

// Step 2: the last step's contacts start this step without force and, unless queried again, without
// friction history (both lists are ascending).
void FeTool::forget_last_contacts() {
  std::size_t k = 0;
  for (const std::uint32_t i : contacts_) {
    pfx_[i] = pfy_[i] = 0.0;
    if (three_d_) pfz_[i] = 0.0;
    while (k < query_.size() && query_[k] < i) ++k;
    if (k == query_.size() || query_[k] != i) {
      htx_[i] = hty_[i] = 0.0;
      if (three_d_) htz_[i] = 0.0;
    }
  }
}

// Step 3, one queried particle i = query_[k]: signed distance, gap, penalty + approach damping,
// Coulomb return map (docs/numerics.md §6.1-§6.3); adds (f_N + f_T)/m to its acceleration and fills
// slot k of the per-query scratch for the reductions. Writes only particle i and slot k.
template <class V>
void FeTool::contact_of_query(sph::Particles& p, std::size_t k, double t, double dt) {
  constexpr bool kThreeD = std::is_same_v<V, contact::Vec3>;
  const std::size_t i = query_[k];
  const double mu = params_.cf, alpha = params_.alpha_c, xi = params_.damping_xi;
  qftx_[k] = qfty_[k] = qpow_[k] = qint_[k] = qtq_[k] = qheat_tool_[k] = qheat_fric_[k] = qheat_part_[k] = 0.0;
  if constexpr (kThreeD) qftz_[k] = 0.0;
  qstick_[k] = 0;
  const Vec2 xw{p.x[i], p.y[i]};
  SignedDistance sd;
  if constexpr (kThreeD)  // the prism's side faces (|z| <= half width, select_queries)
    sd = params_.use_fcl ? mesh_->query(xw, p.z[i]) : contact::signed_distance(profile_.polygon(), pose_.to_local(xw));
  else
    sd = params_.use_fcl ? mesh_->query(xw) : contact::signed_distance(profile_.polygon(), pose_.to_local(xw));
  cqx_[i] = xw.x;
  cqy_[i] = xw.y;
  cqd_[i] = sd.distance;
  cqt_[i] = travel_;
  qdist_[k] = sd.distance;
  const double g = contact::gap(sd.distance, params_.r_c);
  qgap_[k] = g;
  if (!(g < 0.0)) {
    htx_[i] = hty_[i] = 0.0;
    if constexpr (kThreeD) htz_[i] = 0.0;
    return;
  }
  const double m = p.m[i];
  const V nw = spatial<V>(pose_.dir_to_world(sd.normal), 0.0);  // (a side face's normal has no z part)
  const Vec2 pw = pose_.to_world(sd.nearest);
  Vec2 vt2;
  motion_.velocity(t, pw.x, pw.y, vt2.x, vt2.y);
  const V vt = spatial<V>(vt2, 0.0);  // the in-plane motion: v_z = 0
  V vi;
  if constexpr (kThreeD) vi = V{p.vx[i], p.vy[i], p.vz[i]};
  else vi = V{p.vx[i], p.vy[i]};
  const V v_rel = vi - vt;
  const double k_pen = contact::penalty_stiffness(alpha, m, dt);
  const V f_n = contact::penalty_normal_force(alpha, m, dt, g, nw) +
                contact::approach_damping_force(xi, k_pen, m, dot(v_rel, nw), nw);
  const V f_old = dir_to_world(pose_, spatial<V>({htx_[i], hty_[i]}, kThreeD ? htz_[i] : 0.0));
  const contact::FrictionResultT<V> fr = contact::coulomb_return_map(f_old, v_rel, nw, k_pen, dt, mu, norm(f_n));
  const V h = dir_to_local(pose_, fr.force);
  htx_[i] = h.x;
  hty_[i] = h.y;
  qstick_[k] = (mu > 0.0 && !fr.slip) ? 1 : 0;
  const V f = f_n + fr.force;
  p.ax[i] += f.x / m;
  p.ay[i] += f.y / m;
  pfx_[i] = f.x;
  pfy_[i] = f.y;
  qftx_[k] = fr.force.x;
  qfty_[k] = fr.force.y;
  if constexpr (kThreeD) {
    htz_[i] = z_of(h);
    p.az[i] += z_of(f) / m;
    pfz_[i] = z_of(f);
    qftz_[k] = z_of(fr.force);
  }
  qpow_[k] = dot(f, vt);                   // f_i . v_tool(p_i), docs/numerics.md §7.1
  qint_[k] = -dot(f, v_rel);               // -f_i . (v_i - v_tool(p_i)), docs/numerics.md §7.1 (FE tool)
  qtq_[k] = cross(pw - torque_centre(), -planar(f));  // ((p_i - c) x F_tool,i)_z
  if (params_.heat && p.has_heat_flow()) {
    // interface conductance h A_i (T_tool - T_i) into the particle, and the friction heat of a slipping
    // contact -f_T . v_t >= 0 split beta : 1 - beta between tool and particle (docs/numerics.md §6.6)
    // the particle's contact area A_i: 2D sqrt(V_i) (a length: the flow per unit width), 3D V_i^(2/3) [m^2]
    const double vol = m / p.rho[i];
    const double area = three_d_ ? std::pow(vol, 2.0 / 3.0) : std::sqrt(vol);
    const double q_cond = params_.conductance * area * (T_tool_ - p.T[i]);
    const double q_fric = fr.slip ? -dot(fr.force, contact::tangential_part(v_rel, nw)) : 0.0;
    const double beta = params_.friction_to_tool;
    const double q_part = q_cond + (1.0 - beta) * q_fric;
    p.qdot[i] += q_part;
    qheat_part_[k] = q_part;
    qheat_tool_[k] = -q_cond + beta * q_fric;
    qheat_fric_[k] = q_fric;
  }
}

// Step 4: serial reductions in index order (query_ is ascending), so every output is bit-identical
// for any thread count; the new contact list; the diagnostics.
void FeTool::reduce_contacts(const sph::Particles& p, double min_dist, double dt) {
  double sfx = 0, sfy = 0, sfz = 0, sftx = 0, sfty = 0, spow = 0, sint = 0, stq = 0, sqt = 0, sqf = 0, sqp = 0;
  double t_iface = -std::numeric_limits<double>::infinity();
  sph::ToolDiagnostics d;
  long stick = 0;
  contacts_.clear();
  const std::size_t nq = query_.size();
  for (std::size_t k = 0; k < nq; ++k) {
    min_dist = std::min(min_dist, qdist_[k]);
    if (!(qgap_[k] < 0.0)) continue;
    const std::uint32_t i = query_[k];
    contacts_.push_back(i);
    sfx += pfx_[i];
    sfy += pfy_[i];
    if (three_d_) sfz += pfz_[i];
    sftx += qftx_[k];
    sfty += qfty_[k];
    spow += qpow_[k];
    sint += qint_[k];
    stq += qtq_[k];
    sqt += qheat_tool_[k];
    sqf += qheat_fric_[k];
    sqp += qheat_part_[k];
    if (p.has_temperature()) t_iface = std::max(t_iface, p.T[i]);
    ++d.contacts;
    stick += qstick_[k];
    d.max_penetration_m = std::max(d.max_penetration_m, -qgap_[k]);
  }
  d.min_distance_m = min_dist;
  fx_ = -sfx;
  fy_ = -sfy;
  fz_ = -sfz;
  ffx_ = -sftx;
  ffy_ = -sfty;
  power_ = spow;
  iface_power_ = sint;
  mz_ = stq;
  stick_ = stick;
  q_tool_ = sqt;
  q_fric_ = sqf;
  q_part_ = sqp;
  T_iface_ = std::isfinite(t_iface) ? t_iface : std::numeric_limits<double>::quiet_NaN();  // no contact: NaN
  if (params_.heat) T_tool_ += dt * sqt / params_.tool_heat_capacity;  // the lumped body, explicit
  d.fallbacks = mesh_->fallbacks();
  diag_ = d;
  queries_ = static_cast<long>(nq);
}

}  // namespace cc::fem
