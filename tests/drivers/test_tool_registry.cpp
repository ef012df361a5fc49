// The tool-model registry (issue 16, items 1 and 8): a tool model registered from this test alone,
// without a line changed anywhere else, is chosen by --tool, planned, built, stepped and written by
// the driver like the built-in ones. The test model is a "ghost" tool: it touches no particle and
// reports a constant force, so the file's forces show the driver's sign convention and width factor
// (Fc = -F.e_c b, Ff = F.e_f b; orthogonal scene: e_c = +x, e_f = +y).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "drivers/options.hpp"
#include "drivers/output_h5.hpp"
#include "drivers/run.hpp"
#include "drivers/scene.hpp"
#include "drivers/tool_model.hpp"

namespace {
namespace fs = std::filesystem;
using namespace cc::drivers;

constexpr double kForceX_N_m = -1000.0;  // force on the tool per unit thickness [N/m]
constexpr double kForceY_N_m = 250.0;

// Counts how often the solver called it, so the test sees the driver stepping this model.
struct GhostCalls {
  long moves = 0, contributions = 0;
};

class GhostTool : public cc::sph::Tool {
 public:
  GhostTool(cc::sph::RigidMotion motion, double x0, double y0, std::shared_ptr<GhostCalls> calls)
      : motion_(motion), x0_(x0), y0_(y0), calls_(std::move(calls)) {}
  std::string name() const override { return "ghost"; }
  void move_to(double t, cc::sph::Particles&) override {
    ++calls_->moves;
    motion_.place(t, x0_, y0_, x_, y_);
  }
  void add_contribution(cc::sph::Particles&, double, double) override { ++calls_->contributions; }
  double force_x() const override { return kForceX_N_m; }
  double force_y() const override { return kForceY_N_m; }
  double torque() const override { return 0.0; }
  double power_on_workpiece() const override { return 0.0; }
  void velocity_at(double, double, double& vx, double& vy) const override { vx = vy = 0.0; }
  cc::sph::ToolDiagnostics diagnostics() const override { return {}; }
  std::vector<double> outline_m() const override { return {x_, y_, x_ + 1e-4, y_, x_, y_ + 1e-4}; }

 private:
  cc::sph::RigidMotion motion_;
  double x0_, y0_, x_ = 0, y_ = 0;
  std::shared_ptr<GhostCalls> calls_;
};

ToolModel ghost_model(std::shared_ptr<GhostCalls> calls) {
  ToolModel m;
  m.name = "ghost";
  m.label = "Ghost";
  m.description = "test-only tool without contact";
  m.long_name = "the ghost tool";
  m.element_count_attribute = "n_ghost_points";
  m.build = [calls](const ToolContext& c) {
    ToolBuild tb;
    tb.tool = std::make_unique<GhostTool>(c.placed.motion, c.placed.tool_x0_m, c.placed.tool_y0_m, calls);
    tb.n_tool_elements = 3;
    return tb;
  };
  m.write_attributes = [](RunWriter& out, const Options&) { out.set_attribute("ghost_note", "no contact"); };
  return m;
}

ParseResult parse_with(const ToolRegistry& tools, std::vector<std::string> args) {
  args.insert(args.begin(), "cutcompare");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return parse_options(static_cast<int>(argv.size()), argv.data(), tools);
}

TEST(ToolRegistry, TestModelRunsThroughTheDriver) {
  auto calls = std::make_shared<GhostCalls>();
  ToolRegistry tools = builtin_tool_models();
  tools.add(ghost_model(calls));
  const fs::path dir = fs::path(CC_BINARY_DIR) / "test-output" / "tool_registry";
  fs::create_directories(dir);
  const std::string out = (dir / "ghost.h5").string();
  const ParseResult pr = parse_with(tools, {"--tool", "ghost", "--resolution", "4", "--t-end-ms", "0.01", "--frames",
                                            "1", "--threads", "1", "--quiet", "--overwrite", "--out", out});
  ASSERT_EQ(pr.action, ParseResult::Action::Run) << pr.message;
  const std::vector<PlannedRun> runs = planned_runs(pr.options);
  ASSERT_EQ(runs.size(), 1u);
  ASSERT_EQ(runs[0].model->name, "ghost");
  omp_set_num_threads(1);
  const RunResult r = run_simulation(pr.options, runs[0]);
  EXPECT_EQ(r.exit_code, 0) << r.status;
  EXPECT_EQ(r.row.model, "Ghost");
  EXPECT_TRUE(std::isnan(r.row.cf));
  EXPECT_GT(calls->moves, 0);
  EXPECT_EQ(calls->contributions, r.n_steps);

  RunReader rd(out);
  EXPECT_EQ(rd.attribute_string("status"), "completed");
  EXPECT_EQ(rd.attribute_string("tool"), "ghost");
  EXPECT_EQ(rd.attribute_long("n_ghost_points"), 3);
  EXPECT_EQ(rd.attribute_string("ghost_note"), "no contact");
  EXPECT_FALSE(rd.has_attribute("cf"));
  EXPECT_FALSE(rd.has_attribute("sph_tool_state"));  // the SPH model's own attributes stay its own
  const double b = build_scene(pr.options).width_m;
  for (double fc : rd.read_doubles("/force/Fc_N")) EXPECT_NEAR(fc, -kForceX_N_m * b, 1e-9);
  for (double ff : rd.read_doubles("/force/Ff_N")) EXPECT_NEAR(ff, kForceY_N_m * b, 1e-9);
  EXPECT_EQ(rd.frame_groups().size(), 2u);  // the t = 0 frame and the end state
}

TEST(ToolRegistry, TestModelJoinsChoicesPlansAndNames) {
  ToolRegistry tools = builtin_tool_models();
  tools.add(ghost_model(std::make_shared<GhostCalls>()));
  // --tool all runs every registered model, in registration order; one file per run
  const ParseResult all = parse_with(tools, {"--out", "/nonexistent-study"});
  ASSERT_EQ(all.action, ParseResult::Action::Run) << all.message;
  const auto runs = planned_runs(all.options);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[3].model->name, "ghost");
  EXPECT_EQ(runs[3].out_path, "/nonexistent-study/orthogonal_ghost.h5");
  // the default output name follows the model's file stem
  const ParseResult one = parse_with(tools, {"--tool", "ghost", "--print-config"});
  EXPECT_EQ(one.exit_code, 0) << one.message;
  EXPECT_EQ(one.options.out_path, one.options.run_dir + "/orthogonal_ghost.h5");
  EXPECT_NE(one.message.find("tool = \"ghost\""), std::string::npos) << one.message;
  // options another model owns are refused with this one, naming the owner
  const ParseResult fe = parse_with(tools, {"--tool", "ghost", "--penalty-alpha", "0.3"});
  EXPECT_EQ(fe.exit_code, 2);
  EXPECT_NE(fe.message.find("only to the FE tool"), std::string::npos) << fe.message;
  // --help lists it
  const ParseResult help = parse_with(tools, {"--help"});
  EXPECT_NE(help.message.find("ghost = test-only tool without contact"), std::string::npos) << help.message;
  // the built-in registry does not know it
  const ParseResult plain = parse_with(builtin_tool_models(), {"--tool", "ghost"});
  EXPECT_EQ(plain.exit_code, 2);
}

TEST(ToolRegistry, RefusesReservedAndDuplicateNames) {
  ToolRegistry tools = builtin_tool_models();
  ToolModel all = ghost_model(std::make_shared<GhostCalls>());
  all.name = "all";
  EXPECT_THROW(tools.add(all), std::invalid_argument);
  ToolModel twice = ghost_model(std::make_shared<GhostCalls>());
  twice.name = "fem";
  EXPECT_THROW(tools.add(twice), std::invalid_argument);
  ToolModel no_factory = ghost_model(std::make_shared<GhostCalls>());
  no_factory.build = nullptr;
  EXPECT_THROW(tools.add(no_factory), std::invalid_argument);
}

}  // namespace
