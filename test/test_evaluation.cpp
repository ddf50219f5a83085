// Validation flights and offline replay, each launch run to its end on a master of its own (the
// independent ones side by side): with a tiny checkpoint written here, evaluate.launch flies and
// reports distances and time per metre (network, reactive and random policies); replay.launch
// replays the flights' bag and gives, for every recorded step, the Q-values this test computes
// itself; missing checkpoints, bags without observations and truncated bags are clear errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "common/run_dir.h"
#include "evaluation/listeners.h"
#include "learner/dqn.h"
#include "roslaunch.h"
#include "run_command.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/EpisodeWorld.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/StepInfo.h"

namespace fs = std::filesystem;

namespace {

const fs::path kTiny = fs::path(UAV_DQN_SOURCE_DIR) / "test/config/tiny.yaml";

// roslaunch uav_dqn FILE ARGS (the arguments for roslaunch / roslaunchAll).
std::string launchArgs(const std::string& file, const std::string& args) { return "uav_dqn " + file + " " + args; }

std::vector<std::vector<std::string>> readCsv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

class Evaluation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("uav_dqn_evaluation_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "run");
    fs::copy_file(kTiny, dir_ / "run/algorithm.yaml");
    // Trained with the small camera (as the learner records it); the flights below use the paper's.
    std::ofstream(dir_ / "run/training.yaml") << "camera: 'small'\nappearance: 'randomized'\nworld: 'long_corridor'\n";
    uav_dqn::learner::DqnLearner learner(uav_dqn::learner::loadLearnerConfig(kTiny.string()));
    learner.saveCheckpoint((dir_ / "run/checkpoint.pt").string(), false);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
};
fs::path Evaluation::dir_;

}  // namespace

// What a flight says about its policy's training camera (training.yaml beside the checkpoint).
TEST(CameraNote, AWarningOnlyForAnotherCamera) {
  const fs::path d = fs::temp_directory_path() / ("uav_dqn_camera_note_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string checkpoint = (d / "checkpoint.pt").string();
  using uav_dqn::evaluation::cameraNote;
  EXPECT_EQ(cameraNote(checkpoint, "d435").text.find("no training.yaml beside"), 0u) << cameraNote(checkpoint, "d435").text;
  EXPECT_FALSE(cameraNote(checkpoint, "d435").warning);
  std::ofstream(d / "training.yaml") << "camera: 'd435'\nappearance: 'randomized'\n";
  EXPECT_EQ(cameraNote(checkpoint, "d435").text, "");
  EXPECT_EQ(cameraNote(checkpoint, "").text, "");  // no camera named: nothing to compare
  const auto other = cameraNote(checkpoint, "pedra");
  EXPECT_TRUE(other.warning);
  EXPECT_EQ(other.text.find("this policy was trained with camera:=d435 and flies with camera:=pedra"), 0u) << other.text;
  std::ofstream(d / "training.yaml") << "camera: [unclosed\n";
  const auto broken = cameraNote(checkpoint, "pedra");
  EXPECT_TRUE(broken.warning);
  EXPECT_NE(broken.text.find("training.yaml is not readable"), std::string::npos) << broken.text;
  fs::remove_all(d);
}

// The action grid a policy was trained with (training.yaml's `actions`; without it, the paper's
// pedra): another one is a reason to refuse the flight.
TEST(TrainedActions, AnotherGridIsARefusal) {
  const fs::path d = fs::temp_directory_path() / ("uav_dqn_actions_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string checkpoint = (d / "checkpoint.pt").string();
  EXPECT_EQ(uav_dqn::trainedActions(checkpoint), "") << "no training.yaml: not known";
  EXPECT_EQ(uav_dqn::actionsMismatch(checkpoint, "wide_yaw"), "");
  std::ofstream(d / "training.yaml") << "camera: 'd435'\n";  // written before the presets
  EXPECT_EQ(uav_dqn::trainedActions(checkpoint), "pedra");
  EXPECT_EQ(uav_dqn::actionsMismatch(checkpoint, "pedra"), "");
  EXPECT_NE(uav_dqn::actionsMismatch(checkpoint, "wide_yaw").find("trained with actions:=pedra and would fly with "
                                                                  "actions:=wide_yaw"),
            std::string::npos);
  std::ofstream(d / "training.yaml") << "camera: 'd435'\nactions: 'wide_yaw'\n";
  EXPECT_EQ(uav_dqn::actionsMismatch(checkpoint, "wide_yaw"), "");
  EXPECT_NE(uav_dqn::actionsMismatch(checkpoint, "pedra"), "");
  EXPECT_EQ(uav_dqn::actionsMismatch(checkpoint, ""), "") << "a flight whose grid has no name: nothing to compare";
  std::ofstream(d / "training.yaml") << "actions: [unclosed\n";
  EXPECT_THROW(uav_dqn::actionsMismatch(checkpoint, "pedra"), std::runtime_error);
  fs::remove_all(d);
}

TEST_F(Evaluation, FlightsAreReportedAndReplayedStepByStep) {
  // Paths as people type them: relative to the directory roslaunch is started in.
  const fs::path flights = dir_ / "flights", before = fs::current_path();
  fs::current_path(dir_);
  setenv("PWD", dir_.c_str(), 1);
  const LaunchResult ev =
      roslaunch(launchArgs("evaluate.launch", "checkpoint:=run/checkpoint.pt flights:=3 distance_cap_m:=6 run_dir:=flights"), 120);
  fs::current_path(before);
  setenv("PWD", before.c_str(), 1);
  ASSERT_EQ(ev.status, 0) << ev.log;
  // A camera other than the training's is said at the start.
  EXPECT_NE(ev.log.find("this policy was trained with camera:=small and flies with camera:=pedra"), std::string::npos)
      << ev.log;
  // No learner belongs to an evaluation: nothing says one is gone.
  EXPECT_EQ(ev.log.find("the learner is gone"), std::string::npos) << ev.log;
  EXPECT_NE(ev.log.find("flight 3/3: "), std::string::npos) << ev.log;
  EXPECT_NE(ev.log.find("flight distance: "), std::string::npos) << ev.log;
  EXPECT_NE(ev.log.find("processing time per metre: "), std::string::npos) << ev.log;
  const auto rows = readCsv(flights / "flights.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) {
    const double distance = std::stod(r[4]);
    EXPECT_GT(distance, 0.0);
    EXPECT_LE(distance, 6.0 + 0.41);  // the cap ends a flight within one step past it
    EXPECT_GT(std::stod(r[5]), 0.0) << "time per metre";
  }
  EXPECT_TRUE(fs::exists(flights / "flights.md"));

  // The bag holds every flight whole: one final observation per flight and one per action.
  const fs::path bag_path = flights / "flights_0.bag";
  ASSERT_TRUE(fs::exists(bag_path));
  std::vector<uav_dqn::Experience> observations;
  size_t episodes = 0, steps = 0;
  {
    rosbag::Bag bag(bag_path.string(), rosbag::bagmode::Read);
    for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
      if (auto e = m.instantiate<uav_dqn::Experience>()) observations.push_back(*e);
      if (auto s = m.instantiate<uav_dqn::EpisodeStats>()) ++episodes, steps += s->steps;
    }
  }
  EXPECT_EQ(episodes, 3u);
  EXPECT_EQ(observations.size(), steps + 3);

  // Replay: one row per recorded observation, with the Q-values of the same policy computed here.
  const LaunchResult rp = roslaunch(launchArgs("replay.launch", "bag:=" + bag_path.string() + " checkpoint:=" +
                                                                     (dir_ / "run/checkpoint.pt").string() + " rate:=4"),
                                    120);
  ASSERT_EQ(rp.status, 0) << rp.log;
  EXPECT_NE(rp.log.find(std::to_string(observations.size()) + " of " + std::to_string(observations.size()) +
                        " recorded observations replayed"), std::string::npos) << rp.log;
  EXPECT_NE(rp.log.find("(100.0 %), with "), std::string::npos) << "the greedy flights and their replay disagree";
  const auto replayed = readCsv(flights / "flights_0_replay.csv");
  ASSERT_EQ(replayed.size(), observations.size());
  uav_dqn::learner::Policy policy(uav_dqn::learner::loadLearnerConfig(kTiny.string()).network, 0);
  policy.loadCheckpointWeights((dir_ / "run/checkpoint.pt").string());
  uav_dqn::learner::RecurrentState state;
  for (size_t i = 0; i < observations.size(); ++i) {
    const uav_dqn::Experience& e = observations[i];
    const auto& row = replayed[i];
    ASSERT_EQ(std::stoul(row[1]), e.episode);
    ASSERT_EQ(std::stoul(row[2]), e.step);
    if (e.step == 0) state = {};
    const auto act = policy.act(e.observation.data.data(), state, 1.0, false);
    std::stringstream q(row[10]);
    std::string v;
    for (size_t a = 0; std::getline(q, v, ';'); ++a) EXPECT_NEAR(std::stod(v), act.q[a], 1e-4) << "row " << i;
    const bool last = e.action == uav_dqn::Experience::NO_ACTION;
    EXPECT_EQ(std::stoi(row[4]), last ? -1 : e.action);
    if (!last) {
      EXPECT_EQ(row[7], "1") << "the greedy recorded policy and its replay disagree at row " << i;
      EXPECT_TRUE(std::isfinite(std::stod(row[9]))) << "no TD error at row " << i;
    }
  }
}

// Both reference policies fly, and flight i of each starts at the same pose (the sim's draw i,
// whatever resets the actors made before): the policies are compared on the same starts.
TEST_F(Evaluation, ReferencePoliciesFlyTheSameValidation) {
  const std::vector<std::string> policies = {"reactive", "random"};
  std::vector<std::string> launches;
  for (const std::string& policy : policies)
    launches.push_back(launchArgs("evaluate.launch", "policy:=" + policy + " flights:=3 distance_cap_m:=10 "
                                  "record_observations:=false run_dir:=" + (dir_ / ("flights_" + policy)).string()));
  const std::vector<LaunchResult> ev = roslaunchAll(launches, 120);  // side by side
  std::map<std::string, std::vector<geometry_msgs::Pose>> starts;
  for (size_t p = 0; p < policies.size(); ++p) {
    const std::string& policy = policies[p];
    const fs::path flights = dir_ / ("flights_" + policy);
    ASSERT_EQ(ev[p].status, 0) << ev[p].log;
    const auto rows = readCsv(flights / "flights.csv");
    EXPECT_EQ(rows.size(), 3u) << policy;
    // The start of each flown episode (a watchdog's reset under load starts an episode no flight
    // flies: the sim's counter moves on, the flight's draw does not).
    std::set<uint32_t> flown;
    for (const auto& r : rows) flown.insert(static_cast<uint32_t>(std::stoul(r.at(2))));  // flight,agent,episode,...
    rosbag::Bag bag((flights / "flights_0.bag").string(), rosbag::bagmode::Read);
    for (const rosbag::MessageInstance& m : rosbag::View(bag))
      if (auto i = m.instantiate<uav_dqn::StepInfo>())
        if (i->step == 0 && i->status == uav_dqn::StepInfo::STEPPED && flown.count(i->episode))
          starts[policy].push_back(i->pose);
  }
  ASSERT_EQ(starts["reactive"].size(), 3u);
  ASSERT_EQ(starts["random"].size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const auto &a = starts["reactive"][i], &b = starts["random"][i];
    EXPECT_DOUBLE_EQ(a.position.x, b.position.x) << "flight " << i;
    EXPECT_DOUBLE_EQ(a.position.y, b.position.y) << "flight " << i;
    EXPECT_DOUBLE_EQ(a.orientation.z, b.orientation.z) << "flight " << i;
  }
  EXPECT_NE(starts["reactive"][0].position.x, starts["reactive"][1].position.x) << "flights share a start";

  // world_tool starts gives the same starts without flying (experiment.py reproduce: what the starts allow),
  // with the world's reach from each: the reactive flights capped at 10 m that succeeded got there.
  const fs::path csv = dir_ / "starts.csv";
  ASSERT_EQ(std::system(("rosrun uav_dqn world_tool starts long_corridor 1000 3 > " + csv.string()).c_str()), 0);
  const auto drawn = readCsv(csv);
  const auto flown = readCsv(dir_ / "flights_reactive/flights.csv");
  ASSERT_EQ(drawn.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::stod(drawn[i][1]), starts["reactive"][i].position.x, 1e-5) << "flight " << i;
    EXPECT_NEAR(std::stod(drawn[i][2]), starts["reactive"][i].position.y, 1e-5) << "flight " << i;
    const double yaw = 2 * std::atan2(starts["reactive"][i].orientation.z, starts["reactive"][i].orientation.w);
    EXPECT_NEAR(std::remainder(std::stod(drawn[i][4]) * M_PI / 180 - yaw, 2 * M_PI), 0.0, 1e-5) << "flight " << i;
    EXPECT_GT(std::stod(drawn[i][5]), 10.0) << "the long corridor's starts reach beyond 10 m";
    if (flown[i][7] == "distance cap") EXPECT_GE(std::stod(flown[i][4]), 10.0 - 1e-6) << "flight " << i;
  }
  EXPECT_NE(std::system("rosrun uav_dqn world_tool starts long_corridor 1000 x > /dev/null 2>&1"), 0);

  // world_tool reach --first I flies flight I of the N from the same start (a benchmark's flight I
  // alone), and refuses a flight that is not among them.
  const fs::path reach = dir_ / "reach.csv";
  ASSERT_EQ(std::system(("rosrun uav_dqn world_tool reach long_corridor 1000 3 --first 2 --cap 2 --beam 4 > " +
                         reach.string()).c_str()), 0);
  const auto planned = readCsv(reach);
  ASSERT_EQ(planned.size(), 2u) << "one flight and the summary line";
  EXPECT_EQ(planned[0][0], "2");
  EXPECT_NEAR(std::stod(planned[0][1]), std::stod(drawn[2][1]), 1e-5);
  EXPECT_NEAR(std::stod(planned[0][2]), std::stod(drawn[2][2]), 1e-5);
  EXPECT_NE(std::system("rosrun uav_dqn world_tool reach long_corridor 1000 3 --first 3 > /dev/null 2>&1"), 0);
}

TEST_F(Evaluation, BadInputsAreClearErrors) {
  // Side by side: a missing checkpoint (the actor says which, and the launch ends without a
  // report), no policy at all, and the reactive flight whose bag (no observations) the replays
  // below read.
  const fs::path no_obs = dir_ / "no_obs";
  const std::vector<LaunchResult> first = roslaunchAll(
      {launchArgs("evaluate.launch", "checkpoint:=" + (dir_ / "run/missing.pt").string() + " algorithm:=" + kTiny.string() +
                                         " record:=false run_dir:=" + (dir_ / "no_flights").string()),
       launchArgs("evaluate.launch", "record:=false run_dir:=" + (dir_ / "no_policy").string()),
       launchArgs("evaluate.launch", "policy:=reactive flights:=1 distance_cap_m:=4 record_observations:=false run_dir:=" +
                                         no_obs.string())},
      120);
  const LaunchResult &ev = first[0], &none = first[1];
  EXPECT_NE(ev.log.find("missing.pt does not exist"), std::string::npos) << ev.log;
  EXPECT_NE(ev.log.find("REQUIRED process [uav0/actor"), std::string::npos) << ev.log;
  EXPECT_FALSE(fs::exists(dir_ / "no_flights/flights.csv"));
  EXPECT_NE(none.log.find("give a trained policy (checkpoint:=RUN/checkpoint.pt)"), std::string::npos) << none.log;
  EXPECT_FALSE(fs::exists(dir_ / "no_policy/flights.csv"));
  ASSERT_EQ(first[2].status, 0) << first[2].log;

  // Replay errors, side by side: a bag without observations, a missing checkpoint, a truncated bag.
  {
    std::ifstream in(no_obs / "flights_0.bag", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir_ / "cut.bag", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const std::string ckpt = " checkpoint:=" + (dir_ / "run/checkpoint.pt").string();
  const std::vector<LaunchResult> rp = roslaunchAll(
      {launchArgs("replay.launch", "bag:=" + (no_obs / "flights_0.bag").string() + ckpt),
       launchArgs("replay.launch", "bag:=" + (no_obs / "flights_0.bag").string() + " checkpoint:=" +
                                       (dir_ / "run/missing.pt").string() + " algorithm:=" + kTiny.string()),
       launchArgs("replay.launch", "bag:=" + (dir_ / "cut.bag").string() + ckpt)},
      60);
  EXPECT_NE(rp[0].log.find("the bag has no uav_dqn/Experience topic"), std::string::npos) << rp[0].log;
  EXPECT_NE(rp[1].log.find("missing.pt: no such checkpoint"), std::string::npos) << rp[1].log;
  EXPECT_NE(rp[2].log.find("cut.bag: cannot read the bag"), std::string::npos) << rp[2].log;
  EXPECT_FALSE(fs::exists(dir_ / "cut_replay.csv"));
}

namespace {

// world_tool digest SET: what a benchmark suite pins.
std::string digest(const std::string& set) {
  std::string d = runCommand("rosrun uav_dqn world_tool digest " + set).second;
  return d.substr(0, d.find('\n'));
}

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

// experiment.py evaluate: an exit status that says whether the flights ran, a last line that says
// where the results are, and no line that calls the report node's normal end a death.
TEST_F(Evaluation, TheWrapperSaysWhetherTheFlightsRan) {
  const std::string script = "/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/experiment.py evaluate ";
  const auto run = runCommand;
  const fs::path good = dir_ / "wrapped";
  const auto [ok_status, ok] = run(script + "policy:=reactive flights:=2 distance_cap_m:=4 record:=false run_dir:=" + good.string());
  EXPECT_EQ(ok_status, 0) << ok;
  EXPECT_NE(ok.find("evaluate: 2 flights; results in " + good.string() + " (flights.csv, flights.md)\n"), std::string::npos) << ok;
  EXPECT_EQ(ok.find("REQUIRED process [uav0/flight_report"), std::string::npos) << ok;
  const auto [bad_status, bad] = run(script + "checkpoint:=" + (dir_ / "run/missing.pt").string() + " algorithm:=" +
                                     kTiny.string() + " record:=false run_dir:=" + (dir_ / "wrapped_bad").string());
  EXPECT_NE(bad_status, 0) << bad;
  EXPECT_NE(bad.find("missing.pt does not exist"), std::string::npos) << bad;
  EXPECT_NE(bad.find("evaluate: failed: "), std::string::npos) << bad;
}


// experiment.py benchmark on a suite of two flights: every policy flies every world of the suite (a
// generated family's flight i in its world FIRST + i), the report pairs them, finished flights
// are kept, and a suite whose worlds the generator no longer makes is refused.
TEST_F(Evaluation, TheBenchmarkFliesTheSuiteAndRefusesAChangedGenerator) {
  const std::string corridor_file =
      runCommand("sha256sum " + std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds/long_corridor.yaml").second.substr(0, 16);
  const std::pair<std::string, std::string> test_digests{digest("corridor:950000-950001"), digest("hall:950000-950001")};
  auto suite = [&](const fs::path& path, const std::string& hall_digest, const std::string& world_digest) {
    std::ofstream(path) << "name: tiny\ngenerator_version: 2\nseed: 2000\nflights: 2\ndistance_cap_m: 8\ncamera: pedra\n"
                           "appearance: fixed\ntraining_range: 0-899999\nranges: {selection: 900000-900001, test: 950000-950001}\n"
                           "families: [corridor, hall]\nworlds: [long_corridor]\nworld_digests: {long_corridor: \""
                        << world_digest << "\"}\ndigests:\n  selection: {corridor: \""
                        << digest("corridor:900000-900001") << "\", hall: \"" << hall_digest << "\"}\n  test: {corridor: \""
                        << test_digests.first << "\", hall: \"" << test_digests.second << "\"}\n";
  };
  suite(dir_ / "suite.yaml", digest("hall:900000-900001"), corridor_file);
  const std::string script = "/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/experiment.py benchmark --references 'reactive gap' ";
  const fs::path out = dir_ / "bench";
  const std::string args = "--suite " + (dir_ / "suite.yaml").string() + " --out " + out.string() +
                           " --policy tiny=" + (dir_ / "run/checkpoint.pt").string();
  const auto [status, log] = runCommand(script + args);
  ASSERT_EQ(status, 0) << log;
  EXPECT_NE(log.find("benchmark: tiny "), std::string::npos) << log;
  EXPECT_NE(log.find("report in " + (out / "benchmark_selection.md").string()), std::string::npos) << log;
  const std::string report = readText(out / "benchmark_selection.md");
  for (const char* part : {"## Overall: the 2 generated families pooled (4 flights per policy)", "| tiny | 4 |", "| gap | 4 |",
                           "## corridor (generated)", "## long_corridor (the paper's world)", "| tiny | 2 |"})
    EXPECT_NE(report.find(part), std::string::npos) << part << "\n" << report;
  const std::string flights = readText(out / "selection/hall/gap/flights.csv");
  EXPECT_NE(flights.find(",hall:900000,"), std::string::npos) << flights;
  EXPECT_NE(flights.find(",hall:900001,"), std::string::npos) << flights;

  const auto [again_status, again] = runCommand(script + args);  // everything is there: nothing flies
  EXPECT_EQ(again_status, 0) << again;
  EXPECT_EQ(again.find("evaluate: "), std::string::npos) << again;

  // The test range: flown once, for a committed selection record of the choice it tests.
  const std::string tiny = " --policy tiny=" + (dir_ / "run/checkpoint.pt").string();
  const std::string test_args = "--suite " + (dir_ / "suite.yaml").string() + " --out " + out.string() + " --range test";
  const auto [no_record_status, no_record] = runCommand(script + test_args + tiny);
  EXPECT_EQ(no_record_status >> 8, 2) << no_record;
  EXPECT_NE(no_record.find("--range test needs --selection"), std::string::npos) << no_record;
  const fs::path sel = dir_ / "sel";
  fs::create_directories(sel);
  const std::string selection_py = "/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/selection.py";
  const auto [rec_status, rec] = runCommand(selection_py + " record --report " + (out / "benchmark_selection.md").string() +
                                            " --rule 'the best overall against the gap rule'" + tiny + " --out " +
                                            (sel / "choice.yaml").string());
  ASSERT_EQ(rec_status, 0) << rec;
  const std::string with_record = test_args + " --selection " + (sel / "choice.yaml").string();
  const auto [uncommitted_status, uncommitted] = runCommand(script + with_record + tiny);
  EXPECT_EQ(uncommitted_status >> 8, 2) << uncommitted;
  EXPECT_NE(uncommitted.find("is not committed"), std::string::npos) << uncommitted;
  const std::string git = "git -C " + sel.string() + " -c user.email=t@t -c user.name=t ";
  ASSERT_EQ(runCommand(git + "init -q && " + git + "add choice.yaml && " + git + "commit -qm choice").first, 0);
  const auto [other_status, other] = runCommand(script + with_record + " --policy tiny=" + (dir_ / "suite.yaml").string());
  EXPECT_EQ(other_status >> 8, 2) << other;
  EXPECT_NE(other.find("is not the one the record chose"), std::string::npos) << other;
  const auto [test_status, test_log] = runCommand(script + with_record + tiny);
  ASSERT_EQ(test_status, 0) << test_log;
  EXPECT_TRUE(fs::exists(out / "test/corridor/tiny/flights.csv"));
  EXPECT_NE(readText(out / "benchmark_test.md").find("## Test protocol"), std::string::npos);
  const auto [twice_status, twice] = runCommand(script + with_record + tiny);
  EXPECT_EQ(twice_status >> 8, 2) << twice;
  EXPECT_NE(twice.find("flown for this record already"), std::string::npos) << twice;
  const auto [forced_status, forced] = runCommand(script + with_record + tiny + " --force-reason 'the report was lost'");
  EXPECT_EQ(forced_status, 0) << forced;
  const std::string test_report = readText(out / "benchmark_test.md");
  EXPECT_NE(test_report.find("forced: the report was lost"), std::string::npos) << test_report;
  EXPECT_NE(test_report.find("flown 2 times for the same choice"), std::string::npos) << test_report;

  suite(dir_ / "changed.yaml", "0123456789abcdef", corridor_file);
  const auto [changed_status, changed] =
      runCommand(script + "--suite " + (dir_ / "changed.yaml").string() + " --out " + (dir_ / "bench2").string());
  EXPECT_NE(changed_status, 0) << changed;
  EXPECT_NE(changed.find("the generator changed"), std::string::npos) << changed;
  EXPECT_FALSE(fs::exists(dir_ / "bench2/selection"));
  // A paper's world whose file changed is refused the same way.
  suite(dir_ / "changed_world.yaml", digest("hall:900000-900001"), "0123456789abcdef");
  const auto [world_status, world_log] =
      runCommand(script + "--suite " + (dir_ / "changed_world.yaml").string() + " --out " + (dir_ / "bench3").string());
  EXPECT_NE(world_status, 0) << world_log;
  EXPECT_NE(world_log.find("the paper's world long_corridor is not suite tiny's"), std::string::npos) << world_log;
  EXPECT_FALSE(fs::exists(dir_ / "bench3/selection"));

  // A policy trained with another action grid (its training.yaml) flies that grid; the rules theirs.
  fs::create_directories(dir_ / "wide_run");
  for (const char* f : {"checkpoint.pt", "algorithm.yaml"}) fs::create_symlink(dir_ / "run" / f, dir_ / "wide_run" / f);
  std::ofstream(dir_ / "wide_run/training.yaml") << "camera: 'small'\nactions: 'wide_yaw'\n";
  const auto [wide_status, wide_log] = runCommand(script + "--suite " + (dir_ / "suite.yaml").string() + " --out " +
                                                  out.string() + " --policy wide=" + (dir_ / "wide_run/checkpoint.pt").string());
  ASSERT_EQ(wide_status, 0) << wide_log;
  EXPECT_NE(readText(out / "selection/hall/wide.log").find("sim: action grid 'wide_yaw'"), std::string::npos)
      << readText(out / "selection/hall/wide.log");
  EXPECT_NE(readText(out / "selection/hall/gap.log").find("sim: action grid 'pedra'"), std::string::npos);
}

// The benchmark's report pairs flights by their start: a policy that flies every start 0.5 m
// farther than the reactive rule, on starts that differ by tens of metres, beats it (an unpaired
// comparison could not tell); one that flies the same is not said to beat it.
TEST_F(Evaluation, TheBenchmarkReportPairsFlightsByTheirStart) {
  const fs::path out = dir_ / "paired";
  std::ofstream(dir_ / "suite50.yaml") << "name: t\ngenerator_version: 2\nseed: 1\nflights: 50\ndistance_cap_m: 100\n"
                                          "camera: pedra\nappearance: fixed\ntraining_range: 0-9\n"
                                          "ranges: {selection: 10-59, test: 60-109}\nfamilies: [corridor]\nworlds: []\n"
                                          "digests: {selection: {corridor: x}, test: {corridor: x}}\n";
  auto write = [&](const std::string& policy, double plus) {
    fs::create_directories(out / "selection/corridor" / policy);
    std::ofstream csv(out / "selection/corridor" / policy / "flights.csv");
    csv << "flight,agent,episode,steps,safe_flight_distance_m,time_per_metre_s,cumulative_reward,end_reason,world,reach_m\n";
    for (int i = 0; i < 50; ++i)
      csv << i << ",uav0," << i + 1 << ",10," << 5.0 + (i * 37 % 50) + plus + 0.01 * (i % 3) << ",0.01,1,crash,corridor:"
          << 10 + i << ",0\n";
  };
  write("reactive", 0.0), write("better", 0.5), write("same", 0.0);
  const auto [status, log] = runCommand("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/benchmark_report.py --suite " +
                                        (dir_ / "suite50.yaml").string() + " --range selection --out " + out.string());
  ASSERT_EQ(status, 0) << log;
  const std::string report = readText(out / "benchmark_selection.md");
  const size_t better = report.find("| better | 50 |"), same = report.find("| same | 50 |");
  ASSERT_NE(better, std::string::npos) << report;
  ASSERT_NE(same, std::string::npos) << report;
  const std::string better_row = report.substr(better, report.find('\n', better) - better);
  const std::string same_row = report.substr(same, report.find('\n', same) - same);
  EXPECT_NE(better_row.find("| beats |"), std::string::npos) << better_row;
  EXPECT_EQ(same_row.find("beats"), std::string::npos) << same_row;
  EXPECT_NE(log.find("benchmark: better 1.02x"), std::string::npos) << log;
  // The trained policies against each other, paired the same way (better minus same).
  const size_t pair = report.find("| better | same |");
  ASSERT_NE(pair, std::string::npos) << report;
  const std::string pair_row = report.substr(pair, report.find('\n', pair) - pair);
  EXPECT_NE(pair_row.find("| 0.50 ± 0.00 | beats |"), std::string::npos) << pair_row;
  // compare_flights.py: the same pairing for any two flight sets.
  const auto [cmp_status, cmp] = runCommand("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) +
                                            "/scripts/compare_flights.py " + (out / "selection/corridor/reactive/flights.csv").string() +
                                            " " + (out / "selection/corridor/better/flights.csv").string() + " --labels reactive,better");
  EXPECT_EQ(cmp_status, 0) << cmp;
  EXPECT_NE(cmp.find("better - reactive, paired over 50 flights: +0.50 ± 0.00 m, 1.02x"), std::string::npos) << cmp;
  EXPECT_NE(cmp.find(": beats"), std::string::npos) << cmp;
  // ... and for a range's worlds pooled (RANGE:POLICY), flight i of a world paired with flight i of
  // the same world: a second world where `better` flies 2 m farther; `same` did not fly it.
  for (const auto& [policy, plus] : {std::pair<std::string, double>{"reactive", 0.0}, {"better", 2.0}}) {
    fs::create_directories(out / "selection/hall" / policy);
    std::ofstream csv(out / "selection/hall" / policy / "flights.csv");
    csv << "flight,agent,episode,steps,safe_flight_distance_m,time_per_metre_s,cumulative_reward,end_reason,world,reach_m\n";
    for (int i = 0; i < 50; ++i)
      csv << i << ",uav0," << i + 1 << ",10," << 30.0 + (i * 13 % 40) + plus << ",0.01,1,distance cap,hall:" << i << ",0\n";
  }
  const std::string range = (out / "selection").string();
  const auto [pool_status, pool] = runCommand("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/compare_flights.py " +
                                              range + ":reactive " + range + ":better --labels reactive,better");
  EXPECT_EQ(pool_status, 0) << pool;
  EXPECT_NE(pool.find("over the worlds both flew: corridor, hall\n"), std::string::npos) << pool;
  EXPECT_NE(pool.find("better: "), std::string::npos) << pool;
  EXPECT_NE(pool.find("50/100 successes"), std::string::npos) << pool;
  EXPECT_NE(pool.find("better - reactive, paired over 100 flights: +1.25 ± 0.15 m"), std::string::npos) << pool;
  EXPECT_NE(pool.find("hall:\n  reactive: "), std::string::npos) << pool;
  EXPECT_NE(pool.find("  better - reactive, paired over 50 flights: +2.00 ± 0.00 m"), std::string::npos) << pool;
  const auto [left_status, left] = runCommand("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/compare_flights.py " +
                                              range + ":same " + range + ":better");
  EXPECT_EQ(left_status, 0) << left;
  EXPECT_NE(left.find("over the worlds both flew: corridor (left out: hall)"), std::string::npos) << left;
  const auto [bad_status, bad] = runCommand("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/compare_flights.py " +
                                            range + ":nobody " + range + ":better");
  EXPECT_NE(bad_status, 0) << bad;
  EXPECT_NE(bad.find("no nobody/flights.csv in any world of"), std::string::npos) << bad;
}

// experiment.py generalize end to end on a tiny budget: a training over a set of worlds (which the
// bag says episode by episode), its metrics, the benchmark of the trained policy beside the
// references, the results copied; run again, it keeps all of it.
TEST_F(Evaluation, TheGeneralizationStudyTrainsOnASetAndBenchmarksIt) {
  std::ofstream(dir_ / "suite.yaml") << "name: tiny\ngenerator_version: 2\nseed: 2000\nflights: 2\ndistance_cap_m: 8\n"
                                        "camera: pedra\nappearance: fixed\ntraining_range: 0-3\n"
                                        "ranges: {selection: 900000-900001, test: 950000-950001}\nfamilies: [corridor]\n"
                                        "worlds: []\ndigests:\n  selection: {corridor: \""
                                     << digest("corridor:900000-900001") << "\"}\n  test: {corridor: x}\n";
  const fs::path out = dir_ / "gen", results = dir_ / "gen_results";
  // The algorithm as a path relative to where the command runs (the nodes run elsewhere, in ~/.ros).
  const std::string cmd = "cd " + kTiny.parent_path().parent_path().string() + " && /usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) +
                          "/scripts/experiment.py generalize --out " + out.string() + " --algorithms config/tiny.yaml"
                          " --iterations 300 --worlds 'corridor:0-3 long_corridor'"
                          " --suite " + (dir_ / "suite.yaml").string() + " --results " + results.string();
  // An attempt that stopped before its first checkpoint left bags (one unreadable): the training
  // from zero does not read them as part of its run.
  fs::create_directories(out / "tiny/seed0");
  std::ofstream(out / "tiny/seed0/train_0_0.bag") << "not a bag";
  std::ofstream(out / "tiny/seed0/train_0_1.bag.active") << "not a bag";
  const auto [status, log] = runCommand(cmd);
  ASSERT_EQ(status, 0) << log;
  EXPECT_NE(log.find("== train tiny seed 0 on the set (from zero)"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out / "tiny/seed0/train_0_1.bag.active"));  // and every .bag there is read below
  EXPECT_TRUE(fs::exists(out / "tiny/seed0/done"));
  const std::string report = readText(results / "benchmark_selection.md");
  EXPECT_NE(report.find("| tiny_seed0 | 2 |"), std::string::npos) << report;
  EXPECT_NE(report.find("| gap | 2 |"), std::string::npos) << report;
  EXPECT_TRUE(fs::exists(results / "benchmark/selection/corridor/tiny_seed0/flights.csv"));
  EXPECT_TRUE(fs::exists(results / "commands.txt"));
  EXPECT_NE(readText(results / "timings.csv").find("train,tiny,0,"), std::string::npos);
  bool metrics = false;
  for (const auto& e : fs::recursive_directory_iterator(results / "tiny/seed0/metrics")) metrics |= e.path().extension() == ".csv";
  EXPECT_TRUE(metrics) << "no metrics CSV copied";
  // The bag says which world every episode flew in: worlds of the set only.
  size_t episodes = 0;
  for (const auto& e : fs::directory_iterator(out / "tiny/seed0")) {
    if (e.path().extension() != ".bag") continue;
    rosbag::Bag bag(e.path().string(), rosbag::bagmode::Read);
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/uav0/episode_world"))) {
      auto w = m.instantiate<uav_dqn::EpisodeWorld>();
      ASSERT_TRUE(w);
      EXPECT_TRUE(w->world == "long_corridor" || w->world.rfind("corridor:", 0) == 0) << w->world;
      ++episodes;
    }
  }
  EXPECT_GT(episodes, 0u);
  const auto [again_status, again] = runCommand(cmd);
  EXPECT_EQ(again_status, 0) << again;
  EXPECT_EQ(again.find("== train"), std::string::npos) << again;
  EXPECT_EQ(again.find("evaluate: "), std::string::npos) << again;
}
