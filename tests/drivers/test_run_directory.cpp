// Tests of the per-run output directory (drivers/run_directory.*): the name, the suffix when a name is
// taken, the refusal to share a directory, and the runs/latest link.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "drivers/run_directory.hpp"

namespace fs = std::filesystem;
using namespace cc::drivers;

namespace {

class RunDirectory : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("cc_test_run_directory_" +
                                         std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

}  // namespace

TEST_F(RunDirectory, NameIsSceneAndUtcTime) {
  // Reason: the name sorts by time and says when the run started, in UTC whatever the local zone:
  // 1798108512 s after the epoch is 2026-12-24 10:35:12 UTC.
  EXPECT_EQ(run_directory_name("orthogonal", 1798108512), "orthogonal-20261224T103512Z");
  EXPECT_EQ(run_directory_name("rotational", 0), "rotational-19700101T000000Z");
}

TEST_F(RunDirectory, TakenNamesGetASuffix) {
  // Reason: two runs in the same second must not share a directory.
  const std::string first = new_run_directory(root_.string(), "orthogonal", 0);
  EXPECT_EQ(first, (root_ / "orthogonal-19700101T000000Z").string());
  claim_run_directory(first);
  const std::string second = new_run_directory(root_.string(), "orthogonal", 0);
  EXPECT_EQ(second, first + "-2");
  claim_run_directory(second);
  EXPECT_EQ(new_run_directory(root_.string(), "orthogonal", 0), first + "-3");
}

TEST_F(RunDirectory, ClaimRefusesAnExistingDirectory) {
  // Reason: a directory that exists may hold another run's files; the run must not write into it.
  const std::string dir = (root_ / "runs" / "orthogonal-19700101T000000Z").string();
  claim_run_directory(dir);  // creates the parents too
  EXPECT_TRUE(fs::is_directory(dir));
  try {
    claim_run_directory(dir);
    FAIL() << "an existing directory was claimed twice";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos) << e.what();
  }
}

TEST_F(RunDirectory, LatestPointsToTheNewestAndIsRelative) {
  // Reason: runs/latest is what the plot step reads; it must follow the newest run and survive a move
  // of the whole runs/ folder (a relative link).
  const std::string a = (root_ / "orthogonal-1").string(), b = (root_ / "orthogonal-2").string();
  claim_run_directory(a);
  claim_run_directory(b);
  std::ofstream(fs::path(b) / "x.h5") << "b";
  EXPECT_EQ(point_latest(a), "");
  EXPECT_EQ(fs::read_symlink(root_ / "latest"), fs::path("orthogonal-1"));
  EXPECT_EQ(point_latest(b), "");
  EXPECT_EQ(fs::read_symlink(root_ / "latest"), fs::path("orthogonal-2"));
  EXPECT_TRUE(fs::exists(root_ / "latest" / "x.h5"));
  EXPECT_TRUE(fs::is_directory(a));  // the older run is untouched
}

TEST_F(RunDirectory, LatestThatIsARealDirectoryIsLeftAloneWithAWarning) {
  // Reason: a user's own directory named latest must never be replaced; the run still goes on.
  fs::create_directories(root_ / "latest");
  std::ofstream(root_ / "latest" / "mine.txt") << "keep";
  const std::string a = (root_ / "orthogonal-1").string();
  claim_run_directory(a);
  const std::string w = point_latest(a);
  EXPECT_NE(w.find("latest"), std::string::npos) << w;
  EXPECT_TRUE(fs::exists(root_ / "latest" / "mine.txt"));
  EXPECT_FALSE(fs::exists(root_ / (".latest." + std::to_string(::getpid()))));
}
