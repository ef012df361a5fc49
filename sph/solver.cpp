#include "sph/solver.hpp"

#include "sph/pair_terms.hpp"
#include "sph/particle_fields.hpp"
#include "sph/solver_internal.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include <omp.h>

namespace cc::sph {

using namespace solver_internal;

Solver::Solver(SolverConfig cfg, ElasticPlastic mat, double dx, double xmin, double xmax,
               double ymin, double ymax)
    : cfg_(cfg), mat_(mat), dx_(dx), h_(cfg.h_over_dx * dx),
      // cell = the Verlet list's radius, so that every pair of the list lies in adjacent cells (h_ is
      // initialised before grid_)
      grid_(xmin, xmax, ymin, ymax, list_radius()) {
  if (cfg_.periodic_z) throw std::invalid_argument("solver: periodic z needs the 3D constructor");
  check_config();
}

Solver::Solver(SolverConfig cfg, ElasticPlastic mat, double dx, double xmin, double xmax, double ymin,
               double ymax, double zmin, double zmax)
    : cfg_(cfg), mat_(mat), dx_(dx), h_(cfg.h_over_dx * dx),
      grid_(xmin, xmax, ymin, ymax, zmin, zmax, list_radius(), cfg.periodic_z), three_d_(true) {
  check_config();
}

void Solver::check_config() {
  const double dx = dx_;
  const SolverConfig& cfg = cfg_;
  if (!(dx > 0)) throw std::invalid_argument("solver: dx must be > 0");
  if (!(cfg.cfl > 0)) throw std::invalid_argument("solver: cfl must be > 0");
  if (!(cfg.h_over_dx >= 1.0)) throw std::invalid_argument("solver: h/dx must be >= 1");
  if (cfg.damage != DamageModel::None && cfg.material != MaterialModel::JohnsonCook)
    throw std::invalid_argument("solver: Johnson-Cook damage requires the Johnson-Cook material");
  if (cfg.material == MaterialModel::JohnsonCook &&
      !(cfg.jc.A > 0 && cfg.jc.B >= 0 && cfg.jc.n > 0 && cfg.jc.C >= 0 && cfg.jc.m >= 0 &&
        cfg.jc.epsdot0 > 0 && cfg.jc.T_melt > cfg.jc.T_room && cfg.jc.c_p > 0 && cfg.jc.chi >= 0))
    throw std::invalid_argument("solver: invalid Johnson-Cook constants");
  if (cfg_.material == MaterialModel::JohnsonCook) {  // the JC set's thermal constants (SolverConfig::thermal)
    cfg_.heat.c_wp = cfg_.jc.c_p;
    cfg_.heat.chi = cfg_.jc.chi;
    cfg_.heat.T0 = cfg_.jc.T_room;
    if (cfg_.thermal == ThermalMode::Off) cfg_.thermal = ThermalMode::Adiabatic;
  }
  const ThermalParams& th = cfg_.heat;
  if (cfg_.thermal != ThermalMode::Off &&
      !(th.k_wp > 0 && th.c_wp > 0 && th.chi >= 0 && th.chi <= 1 && th.k_tool > 0 && th.rho_tool > 0 &&
        th.c_tool > 0 && th.T0 > 0 && th.eta > 0))
    throw std::invalid_argument("solver: invalid thermal constants (k, c, rho > 0, 0 <= chi <= 1, T0 > 0 K)");
  heat_ = cfg_.thermal != ThermalMode::Off;
  conduct_ = cfg_.thermal == ThermalMode::Conduction;
}

double Solver::cfl_dt() const {
  double vmax = cfg_.v_ref;
  if (three_d_)
    for (std::size_t i = 0; i < p_.size(); ++i) vmax = std::max(vmax, std::hypot(p_.vx[i], p_.vy[i], p_.vz[i]));
  else
    for (std::size_t i = 0; i < p_.size(); ++i) vmax = std::max(vmax, std::hypot(p_.vx[i], p_.vy[i]));
  const double dt_mech = cfg_.cfl * h_ / (mat_.c_p_wave() + vmax);
  if (!conduct_) return dt_mech;
  const ThermalParams& th = cfg_.heat;  // diffusion limit of the workpiece and of the tool
  return std::min({dt_mech, conduction_dt_limit(mat_.rho0, th.c_wp, th.k_wp, h_),
                   conduction_dt_limit(th.rho_tool, th.c_tool, th.k_tool, h_)});
}

void Solver::initialize() {
  const std::size_t n = p_.size();
  if (three_d_) {
    if (p_.z.size() != n) throw std::invalid_argument("solver: a 3D solver needs every particle added with z");
    const char* refused = cfg_.pair_list == PairList::Half       ? "the half pair list"
                                                                 : nullptr;
    if (refused != nullptr)
      throw std::invalid_argument(std::string("solver: 3D does not support ") + refused + " yet (issue 33)");
    for (auto* v : {&z0_, &vz0_, &sxz0_, &syz0_, &dzdt_, &dsxz_, &dsyz_, &rzz_, &rxz_, &ryz_, &sezz_}) v->assign(n, 0.0);
    std::fill(p_.az.begin(), p_.az.end(), 0.0);
  } else if (!p_.z.empty()) {
    throw std::invalid_argument("solver: particles with z on a 2D solver (use the 3D constructor)");
  }
  for (auto* v : {&x0_, &y0_, &vx0_, &vy0_, &rho0_, &sxx0_, &syy0_, &sxy0_, &szz0_, &e0_, &dxdt_,
                  &dydt_, &dsxx_, &dsyy_, &dsxy_, &dszz_, &c_, &rxx_, &ryy_, &rxy_, &vol_, &sexx_,
                  &seyy_, &wp_, &tl_})
    v->assign(n, 0.0);
  nnb_.assign(n, 0);
  if (cfg_.gradient_correction && std::any_of(p_.body.begin(), p_.body.end(), [](std::uint8_t b) { return b == kTool; }))
    tool_share_.assign(n, 0.0);
  else
    Field().swap(tool_share_);
  const std::size_t lanes = NeighbourList::kClusterLanes;
  if (cfg_.pair_list == PairList::Cluster && cfg_.skip_clusters_outside_support) {
    cluster_box_.assign((three_d_ ? 6 : 4) * ((n + lanes - 1) / lanes), 0.0);
    cluster_skips_.assign(n, 0);
  } else {
    Field().swap(cluster_box_);
    std::vector<std::uint32_t>().swap(cluster_skips_);
  }
  // Optional material state: allocated only for the model that uses it (EPP, thermal off: none at all).
  const bool jc = cfg_.material == MaterialModel::JohnsonCook;
  if (heat_) {
    if (p_.T.size() != n) p_.T.assign(n, cfg_.heat.T0);
    dq_plastic_.assign(n, 0.0);
    inv_mc_.assign(n, 0.0);
    // heat capacity m c: workpiece and fixed particles m c_wp; tool particles the tool's rho c over their
    // volume m / rho0 (their SPH mass is the workpiece's, docs/numerics.md §5.2)
    const double tool_c = cfg_.heat.rho_tool * cfg_.heat.c_tool / mat_.rho0;
    for (std::size_t i = 0; i < n; ++i)
      inv_mc_[i] = 1.0 / (p_.m[i] * (p_.body[i] == kTool ? tool_c : cfg_.heat.c_wp));
  } else {
    Field().swap(p_.T);
    for (auto* v : {&dq_plastic_, &inv_mc_}) Field().swap(*v);
  }
  if (conduct_) {
    if (p_.qdot.size() != n) p_.qdot.assign(n, 0.0);
    T0_.assign(n, 0.0);
  } else {
    Field().swap(p_.qdot);
    Field().swap(T0_);
  }
  if (jc) {
    p_.epsdot_p.assign(n, 0.0);
  } else {
    Field().swap(p_.epsdot_p);
  }
  if (jc && cfg_.damage == DamageModel::JohnsonCook) {
    if (p_.damage.size() != n) p_.damage.assign(n, 0.0);
  } else {
    Field().swap(p_.damage);
  }
  for (std::size_t i = 0; i < n; ++i) {
    p_.ax[i] = p_.ay[i] = p_.drho[i] = p_.de[i] = 0.0;
    dxdt_[i] = dydt_[i] = 0.0;  // XSPH correction of the previous evaluation
  }
  fixed_idx_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (p_.body[i] == kFixed) fixed_idx_.push_back(static_cast<std::uint32_t>(i));
  // body indicators of the pair loops, fixed for the run (a particle keeps its body): set once here,
  // not in every step's preparation pass, whose stores would take the lines that the neighbouring
  // thread's pair loop reads (docs/performance.md, session 10)
  for (std::size_t i = 0; i < n; ++i) {
    wp_[i] = p_.body[i] == kWp ? 1.0 : 0.0;
    tl_[i] = p_.body[i] == kTool ? 1.0 : 0.0;
  }
  w_dx_ = kernel_W(cfg_.kernel, h_, dx_, dimension());
  dt_ = cfg_.dt_override > 0 ? cfg_.dt_override : cfl_dt();
  t_ = 0.0;
  step_ = 0;
  for (auto* tool : tools_) tool->move_to(0.0, p_);
  xb_.clear();
  rebuild_neighbour_list_if(true);
  build_tool_heat_pairs();  // on the grid of the initial list build
  update_budgets();
  budgets_.energy0 = budgets_.kinetic + budgets_.internal + budgets_.interface;
  budgets_.px0 = budgets_.px;
  budgets_.py0 = budgets_.py;
  budgets_.impulse_x = budgets_.impulse_y = budgets_.tool_work = budgets_.interface = 0.0;
  budgets_.heat_content0 = budgets_.heat_content;
  budgets_.heat_plastic = budgets_.heat_from_tools = budgets_.heat_friction = budgets_.heat_into_tools = 0.0;
  phase_ = PhaseTimes{};
  rho_ext_ = DensityExtremes{};
}


void Solver::refresh_ranges(bool force) {
  const std::size_t parts = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  const bool same_team = ranges_.parts() == parts && ranges_.size() == p_.size();
  if (!force && same_team && !ranges_.rebalance_due(kRebalanceSteps)) return;  // shares unchanged enough
  // the work measure of the configured pair loop (cluster rows count clusters, so 1 per particle)
  const std::uint32_t per_particle = cfg_.pair_list == PairList::Cluster ? 1 : kPairLoopParticleCost;
  ranges_.split(nlist_, p_.size(), parts, per_particle, kBudgetBlock);
}

void Solver::rebuild_neighbour_list_if(bool moved) {
  if (!moved && list_positions_saved()) return;
  xb_ = p_.x;
  yb_ = p_.y;
  if (three_d_) zb_ = p_.z;
  build_neighbour_list_at_saved_positions();
}

void Solver::build_neighbour_list_at_saved_positions() {
  try {
    if (three_d_) grid_.build(xb_, yb_, zb_);
    else grid_.build(xb_, yb_);
  } catch (const ParticleOutsideGrid& e) {
    // A non-finite coordinate is a blow-up, not a particle that left the domain: report it as such.
    const std::string check = (finite(e.x()) && finite(e.y())) ? "particle left the grid" : "NaN/Inf";
    throw UnstableError(check, static_cast<long>(e.particle()), step_,
                        "health check '" + check + "' failed at step " + std::to_string(step_) +
                            ": particle " + std::to_string(e.particle()) + ": " + e.what());
  }
  const ToolToolPair tool_pair{p_.body.data()};
  const double radius = list_radius();
  if (cfg_.pair_list == PairList::Half) {
    nlist_.build(grid_, xb_.data(), yb_.data(), p_.size(), radius,
                 [tool_pair](std::size_t i, std::size_t j) { return j < i || tool_pair(i, j); });
    pair_blocks_.build(nlist_, kPairLoopParticleCost);
    const std::size_t nq = (cfg_.gradient_correction ? 15 : 11) + (conduct_ ? 1 : 0);
    pair_acc_.assign(nq * pair_blocks_.stride(), 0.0);  // slots must start at 0 (the merge clears them)
    tool_rows_.invalidate();  // out of date: wall_neighbours() builds them when a tool asks
  } else if (cfg_.pair_list == PairList::Cluster) {
    if (three_d_) nlist_.build_clusters(grid_, xb_.data(), yb_.data(), zb_.data(), p_.size(), radius, tool_pair);
    else nlist_.build_clusters(grid_, xb_.data(), yb_.data(), p_.size(), radius, tool_pair);
    tool_rows_.invalidate();
  } else if (three_d_) {
    nlist_.build(grid_, xb_.data(), yb_.data(), zb_.data(), p_.size(), radius, tool_pair);
  } else {
    nlist_.build(grid_, xb_.data(), yb_.data(), p_.size(), radius, tool_pair);
  }
  refresh_ranges(true);
}

// The list a tool's wall-state rule reads (Tool::reads_neighbours): the Verlet list itself, or with the
// half list the full rows of the tool particles, built once per list build and only if a tool asks.
// With the cluster list (whose entries are clusters, not particles) the tool rows are found on the grid of
// the list build, at its positions, in the grid's order (as the full list's rows).
const NeighbourList& Solver::wall_neighbours() {
  if (cfg_.pair_list == PairList::Full) return nlist_;
  if (tool_rows_.size() != p_.size() &&
      (!tool_share_.empty() ||
       std::any_of(tools_.begin(), tools_.end(), [](const Tool* t) { return t->reads_neighbours(); }))) {
    const IsTool is_tool{p_.body.data()};
    if (cfg_.pair_list == PairList::Half)
      tool_rows_.build_full_rows(nlist_, is_tool);
    else if (three_d_)
      tool_rows_.build_rows(grid_, xb_.data(), yb_.data(), zb_.data(), p_.size(), list_radius(), is_tool,
                            ToolToolPair{p_.body.data()});
    else
      tool_rows_.build_rows(grid_, xb_.data(), yb_.data(), p_.size(), list_radius(), is_tool,
                            ToolToolPair{p_.body.data()});
  }
  return tool_rows_.size() == p_.size() ? tool_rows_ : nlist_;
}

void Solver::apply_tools_and_supports(double t_half) {
  for (auto* tool : tools_) tool->add_contribution(p_, t_half, dt_);
  // Fixed particles: record the unconstrained acceleration (support reaction), then hold them.
  double sx = 0, sy = 0, sz = 0;
  for (const std::uint32_t i : fixed_idx_) {  // index order
    sx -= p_.m[i] * p_.ax[i];
    sy -= p_.m[i] * p_.ay[i];
    p_.ax[i] = p_.ay[i] = 0.0;
    dxdt_[i] = dydt_[i] = 0.0;
    if (three_d_) {
      sz -= p_.m[i] * p_.az[i];
      p_.az[i] = dzdt_[i] = 0.0;
    }
  }
  supp_x_ = sx;
  supp_y_ = sy;
  supp_z_ = sz;
}

void Solver::apply_tool_particle_state() {
  const ParticleStateContext wall{p_, wall_neighbours(), cfg_.kernel, h_, mat_.K(), mat_.rho0,
                                  c_.data(), vol_.data(), sexx_.data(), seyy_.data(),
                                  three_d_ ? sezz_.data() : nullptr, grid_.period_z()};
  for (auto* tool : tools_) tool->update_particle_state(wall);
}

// Serial over the tool particles in index order (each adds to its workpiece and fixed neighbours), so the
// sums do not depend on the thread count; a few tool rows, a small cost next to the pair loop.
void Solver::update_tool_share() {
  if (tool_share_.empty()) return;
  std::fill(tool_share_.begin(), tool_share_.end(), 0.0);
  const NeighbourList& rows = wall_neighbours();
  const double supp2 = 4.0 * h_ * h_, lz = grid_.period_z();
  const int dim = three_d_ ? 3 : 2;  // the kernel's normalisation
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.body[i] != kTool) continue;
    const std::uint32_t* nb = rows.list(i);
    for (std::uint32_t k = 0, nc = rows.count(i); k < nc; ++k) {
      const std::uint32_t j = nb[k];
      if (p_.body[j] == kTool) continue;
      const double r2 = pair_distance2(p_, i, j, three_d_, lz);
      if (r2 < supp2) tool_share_[j] += vol_[i] * kernel_W(cfg_.kernel, h_, std::sqrt(r2), dim);
    }
  }
}

void Solver::step() {
  const double dt = dt_, half = 0.5 * dt_;
  using clock = std::chrono::steady_clock;
  auto mark = clock::now();
  const auto lap = [&mark](double& acc) {
    const auto now = clock::now();
    acc += std::chrono::duration<double>(now - mark).count();
    mark = now;
  };
  refresh_ranges(false);  // the driver may change the thread count between steps
  // 1. tools to t + dt/2 (the predictor does not move tool particles, and a tool reads no workpiece state)
  const double t_half = t_ + half;
  for (auto* tool : tools_) tool->move_to(t_half, p_);
  // 2. save y^n and predict y^{n+1/2} = y^n + dt/2 f^{n-1/2}; EOS + artificial stress, with the
  // moved-particle check of the Verlet list (which neither reads): one parallel region
  const bool moved = predict_and_prepare();
  if (conduct_) conduct_half_step();
  lap(phase_.predictor);
  // 3. Verlet list, rebuilt only when a particle moved more than skin/2
  rebuild_neighbour_list_if(moved);
  lap(phase_.neighbours);
  // particle tools set their own particles' state by their wall-state rule (Tool::update_particle_state)
  apply_tool_particle_state();
  update_tool_share();
  lap(phase_.prepare);
  // 5. fused pair loop with the Jaumann rate
  dispatch_pair_loop();
  lap(phase_.pair_loop);
  // 7. tool contributions and support reactions at t + dt/2
  apply_tools_and_supports(t_half);
  if (conduct_) tool_heat_pairs();  // after the tools read their particles' heat flow from the workpiece
  double fx_tool = 0, fy_tool = 0, p_tool = 0, p_int = 0, q_tools = 0, q_fric = 0, q_into = 0;
  for (auto* tool : tools_) {
    fx_tool += tool->force_x();
    fy_tool += tool->force_y();
    p_tool += tool->power_on_workpiece();
    p_int += tool->interface_power();
    q_tools += tool->heat_to_particles();
    q_fric += tool->friction_heat();
    q_into += tool->heat_into_tool();
  }
  lap(phase_.tools);
  // 8. corrector y^{n+1} = y^n + dt f^{n+1/2}, radial return and the budget sums (one pass; the
  // budgets cover the workpiece only, which the tools' move_to does not touch); tools to t + dt
  corrector();
  t_ += dt;
  ++step_;
  for (auto* tool : tools_) tool->move_to(t_, p_);
  lap(phase_.corrector);
  // 9. budgets (block sums in block order: deterministic), health checks
  budgets_.impulse_x += dt * (-fx_tool + supp_x_);
  budgets_.impulse_y += dt * (-fy_tool + supp_y_);
  budgets_.tool_work += dt * p_tool;
  budgets_.interface += dt * p_int;
  budgets_.heat_from_tools += dt * q_tools;
  budgets_.heat_friction += dt * q_fric;
  budgets_.heat_into_tools += dt * q_into;
  if (cfg_.health_every > 0 && step_ % cfg_.health_every == 0) check_health();
  lap(phase_.budgets_health);
}

std::vector<std::pair<const char*, Field*>> Solver::state_arrays() {
  // in the order of restart format 2 (drivers/checkpoint.cpp checks names and order): the particle
  // fields (sph/particle_fields.hpp), the solver's lagged rates, the optional material fields, and the
  // positions of the last neighbour-list build (the list, and so every sum's order, is rebuilt from them)
  using Entry = std::pair<const char*, Field*>;
  std::vector<Entry> a;
  const auto fields = [&](bool optional) {
    for (const ParticleField& f : kParticleFields)
      if (f.restart && f.optional == optional) a.emplace_back(f.name, &(p_.*f.member));
  };
  fields(false);
  for (const Entry& e : {Entry{"xsph_x", &dxdt_}, Entry{"xsph_y", &dydt_}, Entry{"dsxx", &dsxx_},
                         Entry{"dsyy", &dsyy_}, Entry{"dsxy", &dsxy_}, Entry{"dszz", &dszz_}})
    a.push_back(e);
  fields(true);
  a.emplace_back("nlist_x", &xb_);
  a.emplace_back("nlist_y", &yb_);
  if (three_d_)  // 3D: the z parts of the lagged rates and of the last list build's positions
    for (const Entry& e : {Entry{"xsph_z", &dzdt_}, Entry{"dsxz", &dsxz_}, Entry{"dsyz", &dsyz_}, Entry{"nlist_z", &zb_}})
      a.push_back(e);
  return a;
}

void Solver::restore_scalars(const Scalars& s) {
  t_ = s.t;
  dt_ = s.dt;
  step_ = s.step;
  supp_x_ = s.supp_x;
  supp_y_ = s.supp_y;
  budgets_ = s.budgets;
  for (auto* tool : tools_) tool->move_to(t_, p_);
  build_neighbour_list_at_saved_positions();
}

std::size_t Solver::memory_bytes() const {
  std::size_t b = 0;
  for (const ParticleField& f : kParticleFields) b += (p_.*f.member).capacity() * sizeof(double);
  for (const auto* v : {&x0_, &y0_, &vx0_, &vy0_, &rho0_, &sxx0_, &syy0_, &sxy0_, &szz0_, &e0_, &dxdt_, &dydt_,
                        &dsxx_, &dsyy_, &dsxy_, &dszz_, &c_, &rxx_, &ryy_, &rxy_, &vol_, &sexx_, &seyy_, &wp_, &tl_,
                        &xb_, &yb_, &inv_mc_, &dq_plastic_, &T0_, &thg_, &cluster_box_, &tool_share_,
                        &z0_, &vz0_, &sxz0_, &syz0_, &dzdt_, &dsxz_, &dsyz_, &rzz_, &rxz_, &ryz_, &sezz_, &zb_})
    b += v->capacity() * sizeof(double);
  b += p_.body.capacity() + nnb_.capacity() * sizeof(int) + grid_.bytes() + nlist_.bytes() + tool_rows_.bytes();
  b += pair_acc_.capacity() * sizeof(double) + pair_blocks_.bytes();
  b += (thi_.capacity() + thj_.capacity() + cluster_skips_.capacity()) * sizeof(std::uint32_t);
  return b;
}

}  // namespace cc::sph
