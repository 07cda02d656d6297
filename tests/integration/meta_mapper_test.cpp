// meta-mapper against real topics and real files: datethin-learn trains, evaluates and predicts
// with a tiny model on a synthetic CSV; the service loads it, maps TaskParameters to MetaParameters
// (L close to the function the data came from, the goal as docs/meta-mapper.md specifies), ignores
// and counts a stale revision, rejects an unknown whorl/epoch with a TaskOutcome, refuses to start
// on a corrupt model file naming it, and exits 0 on SIGINT.
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "design.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>

using namespace datethin;
using namespace datethin::testkit;

using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// The smooth function the synthetic data follows: L [cm] from FL [count], LS, WS [cm], AS [deg].
double true_length_cm(double fl, double ls, double ws, double as) {
  return 10.0 + 0.15 * fl + 0.2 * ls + 0.1 * ws + 0.02 * as + 1.5 * std::sin(ls / 15.0);
}

// Each test's files live in its own temporary directory.
class WorkDirTest : public datethin::test_support::TempDirTest {
 protected:
  [[nodiscard]] fs::path work_dir(const std::string& name) const {
    const auto d = temp_dir_ / name;
    fs::create_directories(d);
    return d;
  }
};
class DatethinLearn : public WorkDirTest {};
class MetaMapperService : public WorkDirTest {};

// `rows` tuples on a fixed pseudo-random design (a small LCG: the test needs no library RNG). With
// `first_fruitlet` an FD column [cm] that L also follows (the five-input mapping).
void write_dataset(const fs::path& csv, int rows, std::uint64_t seed, bool first_fruitlet = false) {
  std::ofstream f(csv);
  f << (first_fruitlet ? "FL,LS,WS,AS,FD,L\n" : "FL,LS,WS,AS,L\n");
  DesignDraws draws(seed);
  const auto uniform = [&draws](double lo, double hi) { return draws.uniform(lo, hi); };
  for (int i = 0; i < rows; ++i) {
    const double fl = uniform(40, 100), ls = uniform(20, 60), ws = uniform(10, 30),
                 as = uniform(-40, 40);
    f << fl << "," << ls << "," << ws << "," << as << ",";
    if (!first_fruitlet) {
      f << true_length_cm(fl, ls, ws, as) << "\n";
      continue;
    }
    const double fd = uniform(2, 20);
    f << fd << "," << true_length_cm(fl, ls, ws, as) + 0.8 * fd << "\n";
  }
}

struct Run {
  ExitStatus status;
  std::string out, err;
};

Run run_program(const std::string& program, const std::vector<std::string>& args,
                std::optional<std::uint32_t> domain, std::chrono::milliseconds timeout = 60s) {
  Run r;
  r.status = run_to_end(bin_path(program), args, domain, timeout, &r.out, &r.err);
  return r;
}
Run run_mapper(const std::vector<std::string>& args, std::uint32_t domain,
               std::chrono::milliseconds timeout = 60s) {
  return run_program("meta-mapper", args, domain, timeout);
}
// The offline workbench (train, evaluate, predict, analyze): no DDS, so no domain.
Run run_learn(const std::vector<std::string>& args) {
  return run_program("datethin-learn", args, std::nullopt);
}

// Trains the model the service tests use (quick grid, a few hundred tuples: about a second).
fs::path train_model(const fs::path& dir) {
  write_dataset(dir / "train.csv", 300, 7);
  fs::create_directories(dir / "models");
  const auto model = dir / "models" / "thinning_w1_e1.json";
  const auto r = run_learn({"train",
                            "--data",
                            (dir / "train.csv").string(),
                            "--inputs",
                            "FL,LS,WS,AS",
                            "--outputs",
                            "L",
                            "--out",
                            model.string(),
                            "--grid",
                            "quick",
                            "--whorl",
                            "1",
                            "--epoch",
                            "1",
                            "--seed",
                            "3",
                            "--threads",
                            "2",
                            "--max-epochs",
                            "400"});
  EXPECT_TRUE(r.status.exited && r.status.code == 0) << r.err;
  return model;
}

}  // namespace

// The workbench's commands on one model, trained once for the suite (about a second).
class DatethinLearnCommands : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    suite_work = new datethin::test_support::TempDir("datethin-learn-commands");
    suite_model = new fs::path(train_model(dir()));
    write_dataset(dir() / "test.csv", 100, 99);
  }
  static void TearDownTestSuite() {
    delete suite_model;
    delete suite_work;
  }
  void SetUp() override { ASSERT_TRUE(fs::exists(model())) << "training failed"; }

  static const fs::path& dir() { return suite_work->path(); }
  static const fs::path& model() { return *suite_model; }
  static fs::path test_csv() { return dir() / "test.csv"; }

 private:
  static inline datethin::test_support::TempDir* suite_work = nullptr;
  static inline fs::path* suite_model = nullptr;
};

TEST_F(DatethinLearnCommands, TrainWritesTheWeightsBesideTheModel) {
  EXPECT_TRUE(fs::exists(dir() / "models" / "thinning_w1_e1.weights.bin"));
}

TEST_F(DatethinLearnCommands, TheModelHeaderSaysHowItWasMadeAndHowWellItDoes) {
  // Self-describing: the command, the whorl/epoch and validation metrics beside the trivial
  // predictor.
  nlohmann::json header;
  std::ifstream(model()) >> header;
  EXPECT_THAT(header["command"].get<std::string>(),
              testing::HasSubstr("datethin-learn train --data"));
  EXPECT_EQ(header["task"], "thinning");
  EXPECT_EQ(header["whorl"], 1);
  EXPECT_EQ(header["metrics"]["split"], "validation");
  EXPECT_LT(header["metrics"]["msae_L"].get<double>(),
            header["metrics"]["trivial_msae_L"].get<double>());
  EXPECT_EQ(header["inputs"][3]["unit"], "deg");
}

TEST_F(DatethinLearnCommands, EvaluateOnAFreshTestSetBeatsTheTrainingMeanClearly) {
  const auto ev =
      run_learn({"evaluate", "--model", model().string(), "--data", test_csv().string()});
  ASSERT_EQ(ev.status.code, 0) << ev.err;
  const auto metrics = nlohmann::json::parse(ev.out);
  const double msae = metrics.at("msae_L").get<double>();
  const double trivial = metrics.at("trivial_msae_L").get<double>();
  EXPECT_LT(msae, 0.06);
  EXPECT_LT(msae, trivial / 2) << ev.out;
  EXPECT_EQ(metrics.at("samples"), 100);
}

TEST_F(DatethinLearnCommands, PredictWritesTheInputsTheOutputsAndTheInDomainFlag) {
  const auto pr = run_learn({"predict", "--model", model().string(), "--data", test_csv().string(),
                             "--out", (dir() / "pred.csv").string()});
  ASSERT_EQ(pr.status.code, 0) << pr.err;
  std::ifstream pred(dir() / "pred.csv");
  std::string first;
  std::getline(pred, first);
  EXPECT_EQ(first, "FL,LS,WS,AS,L,in_domain");
  int lines = 0;
  for (std::string l; std::getline(pred, l);) ++lines;
  EXPECT_EQ(lines, 100);
}

TEST_F(DatethinLearnCommands, AnalyzeWritesThePcaAndLleTablesScriptsAndPlots) {
  const fs::path out = dir() / "analysis";
  const auto an = run_learn({"analyze", "--data", (dir() / "train.csv").string(), "--columns",
                             "FL,LS,WS,AS,L", "--out", out.string()});
  const bool have_gnuplot = find_on_path("gnuplot").has_value();
  if (have_gnuplot) {
    ASSERT_EQ(an.status.code, 0) << an.err;
  } else {  // the tables and scripts are written, the error says what is missing
    EXPECT_EQ(an.status.code, 1) << an.err;
    EXPECT_THAT(an.err, testing::HasSubstr("gnuplot"));
  }
  nlohmann::json summary;
  std::ifstream(out / "summary.json") >> summary;
  EXPECT_EQ(summary["samples"], 300);
  const auto cumulative = summary["pca"]["cumulative_variance_ratio"];
  ASSERT_EQ(cumulative.size(), 5U) << summary.dump();
  EXPECT_NEAR(cumulative.back().get<double>(), 1.0, 1e-6);
  // L is nearly a linear function of the inputs, so the last component carries almost nothing.
  EXPECT_LE(summary["components_for_95_percent"].get<int>(), 4);
  EXPECT_EQ(summary["plots"].size(), 12U) << summary.dump();
  for (const char* f :
       {"pca_loadings.csv", "lle_embedding.csv", "pca_variance.gp", "pca_variance.dat",
        "pca_loadings.gp", "pca_scatter3d.gp", "lle_scatter3d.gp", "lle_scatter3d.dat"}) {
    EXPECT_GT(fs::file_size(out / f), 100U) << f;
  }
  if (!have_gnuplot) return;
  for (const char* f :
       {"pca_variance.png", "pca_loadings.png", "pca_scatter3d.png", "lle_scatter3d.png"}) {
    std::ifstream png(out / f, std::ios::binary);
    char magic[8] = {};
    png.read(magic, 8);
    EXPECT_EQ(std::string(magic, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << f;
    EXPECT_GT(fs::file_size(out / f), 10000U) << f;
  }
}

TEST_F(DatethinLearnCommands, AMissingModelFileExitsOneNamingIt) {
  const auto missing = run_learn(
      {"evaluate", "--model", (dir() / "nope.json").string(), "--data", test_csv().string()});
  EXPECT_EQ(missing.status.code, 1);
  EXPECT_THAT(missing.err, testing::HasSubstr("nope.json"));
}

TEST_F(DatethinLearnCommands, AnInputColumnTheDataLacksExitsOneNamingIt) {
  const auto no_column =
      run_learn({"train", "--data", test_csv().string(), "--inputs", "FL,XX", "--outputs", "L",
                 "--out", (dir() / "x.json").string(), "--whorl", "1", "--epoch", "1"});
  EXPECT_EQ(no_column.status.code, 1);
  EXPECT_THAT(no_column.err, testing::HasSubstr("XX"));
  EXPECT_FALSE(fs::exists(dir() / "x.json"));
}

TEST_F(DatethinLearnCommands, AnUnknownMethodIsAUsageError) {
  const auto bad_method = run_learn({"train", "--data", test_csv().string(), "--inputs", "FL",
                                     "--outputs", "L", "--out", (dir() / "x.json").string(),
                                     "--method", "forest", "--whorl", "1", "--epoch", "1"});
  EXPECT_EQ(bad_method.status.code, 2) << bad_method.err;
  EXPECT_FALSE(fs::exists(dir() / "x.json"));
}

TEST_F(DatethinLearnCommands, TrainingWithoutAWhorlAndEpochIsAUsageError) {
  const auto no_whorl = run_learn({"train", "--data", test_csv().string(), "--inputs", "FL",
                                   "--outputs", "L", "--out", (dir() / "x.json").string()});
  EXPECT_EQ(no_whorl.status.code, 2) << no_whorl.err;
  EXPECT_FALSE(fs::exists(dir() / "x.json"));
}

TEST_F(DatethinLearn, HelpNamesTheCommandsAndAnUnknownOptionIsAUsageError) {
  const auto help = run_learn({"--help"});
  EXPECT_EQ(help.status.code, 0);
  for (const char* command : {"train", "evaluate", "predict", "analyze"})
    EXPECT_THAT(help.out, ::testing::HasSubstr(command));
  EXPECT_EQ(run_learn({"--no-such-option"}).status.code, 2);
  EXPECT_EQ(run_learn({}).status.code, 2) << "a command is required";
}

TEST_F(DatethinLearn, MetaMapperSubcommandStillRunsAndSaysWhereItWent) {
  DomainLease domain;
  const auto dir = work_dir("alias");
  write_dataset(dir / "test.csv", 20, 3);
  const auto missing = run_mapper(
      {"evaluate", "--model", (dir / "nope.json").string(), "--data", (dir / "test.csv").string()},
      domain.id());
  EXPECT_EQ(missing.status.code, 1) << "the alias runs the command";
  EXPECT_THAT(missing.err, ::testing::HasSubstr("is now `datethin-learn evaluate`"));
  EXPECT_THAT(missing.err, ::testing::HasSubstr("nope.json"));
}

TEST_F(DatethinLearn, TrainAndEvaluateTakeTheFirstFruitletDistance) {
  const auto dir = work_dir("first-fruitlet");
  write_dataset(dir / "train.csv", 300, 7, true);
  const auto model = dir / "thinning_w1_e1.json";
  const auto tr = run_learn({"train",
                             "--data",
                             (dir / "train.csv").string(),
                             "--inputs",
                             "FL,LS,WS,AS,FD",
                             "--outputs",
                             "L",
                             "--out",
                             model.string(),
                             "--grid",
                             "quick",
                             "--whorl",
                             "1",
                             "--epoch",
                             "1",
                             "--seed",
                             "3",
                             "--threads",
                             "2",
                             "--max-epochs",
                             "400"});
  ASSERT_EQ(tr.status.code, 0) << tr.err;
  nlohmann::json header;
  std::ifstream(model) >> header;
  EXPECT_EQ(header["inputs"][4], (nlohmann::json{{"name", "FD"}, {"unit", "cm"}}));
  write_dataset(dir / "test.csv", 100, 99, true);
  const auto ev =
      run_learn({"evaluate", "--model", model.string(), "--data", (dir / "test.csv").string()});
  ASSERT_EQ(ev.status.code, 0) << ev.err;
  const auto metrics = nlohmann::json::parse(ev.out);
  EXPECT_LT(metrics.at("msae_L").get<double>(), metrics.at("trivial_msae_L").get<double>() / 2)
      << ev.out;
}

TEST_F(MetaMapperService, PublishesTheModelsTrainingMeanOfLAsTheFixedLength) {
  DomainLease domain;
  const auto dir = work_dir("fixed-length");
  const auto model = train_model(dir);
  nlohmann::json header;
  std::ifstream(model) >> header;
  const double training_mean = header["training"]["output_mean"][0].get<double>();

  const dds::Participant participant(domain.id());
  Probe<datethin_TaskParameters> tasks(participant);
  Probe<datethin_MetaParameters> meta(participant);
  Process mapper(bin_path("meta-mapper"), {"--models", (dir / "models").string()}, domain.id());
  ASSERT_TRUE(tasks.writer().wait_for_matched(1, 20s)) << mapper.stderr_text();
  ASSERT_TRUE(meta.reader().wait_for_matched(1, 20s));
  tasks.writer().write(*thinning_task(12, 1));
  const auto got = meta.collect_n(1, 10s);
  ASSERT_EQ(got.size(), 1U) << mapper.stderr_text();
  EXPECT_DOUBLE_EQ(got[0]->fixed_length_cm, static_cast<double>(static_cast<float>(training_mean)));
  EXPECT_GT(got[0]->fixed_length_cm, 0.0);
}

// A running meta-mapper with the thinning model for whorl 1 epoch 1 and a throwing model, trained
// once for the suite; each test starts its own service in its own DDS domain.
class MappingService : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    models_dir = std::make_unique<datethin::test_support::TempDir>("datethin-mapper-models");
    const fs::path& dir = models_dir->path();
    train_model(dir);
    write_throw_dataset(dir / "throws.csv", 200);
    const auto thr =
        run_learn({"train", "--data", (dir / "throws.csv").string(), "--inputs", "r,alpha",
                   "--outputs", "beta,h,R", "--out", (dir / "models" / "throwing.json").string(),
                   "--method", "kernel-ridge"});
    EXPECT_EQ(thr.status.code, 0) << thr.err;
  }
  static void TearDownTestSuite() { models_dir.reset(); }

  void SetUp() override {
    mapper_.emplace(bin_path("meta-mapper"),
                    std::vector<std::string>{"--models", (models_dir->path() / "models").string()},
                    domain_.id());
    ASSERT_TRUE(tasks_.writer().wait_for_matched(1, 20s)) << mapper_->stderr_text();
    ASSERT_TRUE(meta_.reader().wait_for_matched(1, 20s));
  }

  // The one MetaParameters the service publishes for `task` (nullopt after 10 s).
  std::optional<dds::Owned<datethin_MetaParameters>> mapped(const datethin_TaskParameters& task) {
    tasks_.writer().write(task);
    auto got = meta_.collect_n(1, 10s);
    if (got.size() != 1) return std::nullopt;
    return std::move(got[0]);
  }
  // The newest ServiceStatus once `done` holds for it (nullopt after 10 s).
  std::optional<dds::Owned<datethin_ServiceStatus>> status_when(
      const std::function<bool(const datethin_ServiceStatus&)>& done) {
    auto got = status_.collect([&](const auto& v) { return !v.empty() && done(*v.back()); }, 10s);
    if (got.empty()) return std::nullopt;
    return std::move(got.back());
  }
  bool nothing_mapped_within(std::chrono::milliseconds wait) {
    return meta_.collect([](const auto&) { return false; }, wait).empty();
  }

  inline static std::unique_ptr<datethin::test_support::TempDir> models_dir;
  DomainLease domain_;
  const dds::Participant participant_{domain_.id()};
  Probe<datethin_TaskParameters> tasks_{participant_};
  Probe<datethin_MetaParameters> meta_{participant_};
  Probe<datethin_TaskOutcome> outcomes_{participant_};
  Probe<datethin_ServiceStatus> status_{participant_};
  std::optional<Process> mapper_;  // stopped first: declared last
};

TEST_F(MappingService, MapsATaskToTheModelsLengthAndTheDocumentedGoal) {
  const auto mapping = mapped(*thinning_task(11, 1));
  ASSERT_TRUE(mapping.has_value()) << mapper_->stderr_text();
  const datethin_MetaParameters& m = **mapping;
  EXPECT_EQ(m.task_id, 11U);
  EXPECT_EQ(m.revision, 1U);
  EXPECT_EQ(m.kind, datethin_TASK_THINNING);
  EXPECT_EQ(dds::get_string(m.model_id), "thinning_w1_e1.json");
  EXPECT_TRUE(m.in_domain);
  EXPECT_EQ(m.capture_time_ns, 123456789);
  const double expected_l = true_length_cm(70, 40, 20, 30);
  EXPECT_NEAR(m.remaining_length_cm, expected_l, 0.06 * expected_l);
  // AS = 30 deg for this camera: the hanging end leans to base +y, d = (0, sin 30, -cos 30).
  EXPECT_NEAR(m.cut_direction.x, 0.0, 1e-9);
  EXPECT_NEAR(m.cut_direction.y, 0.5, 1e-9);
  EXPECT_NEAR(m.cut_direction.z, -std::sqrt(3.0) / 2.0, 1e-9);
  EXPECT_NEAR(m.goal_m.x, 1.2, 1e-9);
  EXPECT_NEAR(m.goal_m.y, 0.1 + m.remaining_length_cm / 100.0 * 0.5, 1e-9);
  EXPECT_NEAR(m.goal_m.z, 1.6 - m.remaining_length_cm / 100.0 * std::sqrt(3.0) / 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.bundling_point_m.x, 1.2);
}

TEST_F(MappingService, MapsAThrowWithTheThrowingModelAndCarriesItsFlightModel) {
  Probe<datethin_ThrowRequest> throws(participant_);
  ASSERT_TRUE(throws.writer().wait_for_matched(1, 20s));
  dds::Owned<datethin_ThrowRequest> req;
  req->task_id = 31;
  req->revision = 1;
  req->landing_radius_m = 2.0;
  req->landing_angle_deg = 10.0;
  req->flight_model = datethin_FLIGHT_ADAPTED;
  throws.writer().write(*req);
  const auto got = meta_.collect_n(1, 10s);
  ASSERT_EQ(got.size(), 1U) << mapper_->stderr_text();
  EXPECT_EQ(got[0]->kind, datethin_TASK_THROWING);
  EXPECT_EQ(dds::get_string(got[0]->model_id), "throwing.json");
  EXPECT_NEAR(got[0]->throw_angle_deg, 11.0, 1.0);
  EXPECT_NEAR(got[0]->throw_height_m, 1.2, 0.05);
  EXPECT_NEAR(got[0]->throw_radius_m, 1.9, 0.1);
  EXPECT_DOUBLE_EQ(got[0]->duration_s, 5.0);
  EXPECT_EQ(got[0]->flight_model, datethin_FLIGHT_ADAPTED);
}

TEST_F(MappingService, MapsATaskOutsideTheTrainingRangesAndFlagsIt) {
  auto far = thinning_task(14, 1);
  far->fruitlet_load = 250;
  const auto m = mapped(*far);
  ASSERT_TRUE(m.has_value()) << mapper_->stderr_text();
  EXPECT_EQ((*m)->task_id, 14U);
  EXPECT_FALSE((*m)->in_domain);
}

TEST_F(MappingService, CountsAStaleRevisionAndMapsOnlyTheNewer) {
  const auto r3 = mapped(*thinning_task(12, 3));
  ASSERT_TRUE(r3.has_value()) << mapper_->stderr_text();
  EXPECT_EQ((*r3)->revision, 3U);
  auto r2 = thinning_task(12, 2);
  r2->fruitlet_load = 50;
  tasks_.writer().write(*r2);
  const auto st = status_when([](const datethin_ServiceStatus& s) {
    return dds::get_string(s.service) == "meta-mapper" && counter(s, "stale_revisions") >= 1;
  });
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(counter(**st, "stale_revisions"), 1U);
  EXPECT_GE((*st)->rejected, 1U);
  EXPECT_THAT(dds::get_string((*st)->last_error), testing::HasSubstr("stale revision"));
  EXPECT_TRUE(nothing_mapped_within(500ms));
}

TEST_F(MappingService, RejectsATaskWithNoModelWithAMapperOutcomeAndMapsNothing) {
  tasks_.writer().write(*thinning_task(13, 1, datethin_WHORL_2));
  const auto out = outcomes_.collect([](const auto& v) { return !v.empty(); }, 10s);
  ASSERT_EQ(out.size(), 1U) << mapper_->stderr_text();
  EXPECT_EQ(out[0]->task_id, 13U);
  EXPECT_EQ(out[0]->revision, 1U);
  EXPECT_EQ(out[0]->status, datethin_STATUS_REJECTED);
  EXPECT_EQ(out[0]->stage, datethin_STAGE_MAPPER);
  EXPECT_EQ(dds::get_string(out[0]->reason), "no model for thinning whorl 2 epoch 1");
  EXPECT_TRUE(nothing_mapped_within(500ms));
}

TEST_F(MappingService, AnOutcomeRetiresTheTasksMetaParametersAndALaterRevisionIsRefused) {
  ASSERT_TRUE(mapped(*thinning_task(11, 1)).has_value()) << mapper_->stderr_text();
  dds::Owned<datethin_TaskOutcome> done;
  done->task_id = 11;
  done->revision = 1;
  done->kind = datethin_TASK_THINNING;
  done->status = datethin_STATUS_DONE;
  done->stage = datethin_STAGE_ARM;
  outcomes_.writer().write(*done);
  const auto retired = status_when(
      [](const datethin_ServiceStatus& s) { return counter(s, "retired.MetaParameters") >= 1; });
  ASSERT_TRUE(retired.has_value());
  EXPECT_EQ(counter(**retired, "retired.MetaParameters"), 1U);
  tasks_.writer().write(*thinning_task(11, 5));
  const auto refused = status_when([](const datethin_ServiceStatus& s) {
    return dds::get_string(s.last_error).find("task 11 already ended") != std::string_view::npos;
  });
  EXPECT_TRUE(refused.has_value());
  EXPECT_TRUE(nothing_mapped_within(300ms));
}

TEST_F(MappingService, StopsWithExitCodeZeroOnSigint) {
  // Up and running first: the probes' own writer and reader match each other at once.
  ASSERT_TRUE(status_when([](const datethin_ServiceStatus& s) {
                return dds::get_string(s.service) == "meta-mapper";
              }).has_value());
  const auto st = mapper_->stop();
  EXPECT_TRUE(st.exited);
  EXPECT_EQ(st.code, 0) << mapper_->stderr_text();
}

TEST_F(MetaMapperService, ACorruptModelFileStopsTheServiceNamingIt) {
  DomainLease domain;
  const auto dir = work_dir("corrupt");
  fs::create_directories(dir / "models");
  {
    std::ofstream f(dir / "models" / "thinning_w2_e1.json");
    f << "{\"format\": \"datethin-learning-model\", \"format_version\": 1, ";  // cut off mid-file
  }
  const auto r = run_mapper({"--models", (dir / "models").string()}, domain.id(), 20s);
  EXPECT_TRUE(r.status.exited);
  EXPECT_EQ(r.status.code, 1) << r.err;
  EXPECT_THAT(r.err, testing::HasSubstr("thinning_w2_e1.json"));
}

TEST_F(MetaMapperService, AnEmptyModelFolderStopsTheService) {
  DomainLease domain;
  const auto dir = work_dir("empty");
  fs::create_directories(dir / "models");
  const auto empty = run_mapper({"--models", (dir / "models").string()}, domain.id(), 20s);
  EXPECT_EQ(empty.status.code, 1) << empty.err;
  EXPECT_THAT(empty.err, testing::HasSubstr("no model files"));
}

TEST_F(MetaMapperService, AllowedToRunWithoutModelsItSaysDegradedAndRejectsEveryTask) {
  DomainLease domain;
  const auto dir = work_dir("lenient");
  fs::create_directories(dir / "models");
  {
    std::ofstream c(dir / "config.json");
    c << "{\"allow_missing_models\": true}";
  }
  Process lenient(
      bin_path("meta-mapper"),
      {"--models", (dir / "models").string(), "--config", (dir / "config.json").string()},
      domain.id());
  const dds::Participant participant(domain.id());
  Probe<datethin_TaskParameters> tasks(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Probe<datethin_ServiceStatus> status(participant);
  ASSERT_TRUE(tasks.writer().wait_for_matched(1, 20s)) << lenient.stderr_text();
  // Running without models is reported, not hidden: DEGRADED with the reason.
  const auto degraded = status.collect(
      [](const auto& v) { return !v.empty() && v.back()->state == datethin_SERVICE_DEGRADED; },
      10s);
  ASSERT_FALSE(degraded.empty());
  EXPECT_THAT(dds::get_string(degraded.back()->last_error), testing::HasSubstr("no model files"));
  auto t = thinning_task(21, 1);
  tasks.writer().write(*t);
  const auto out = outcomes.collect([](const auto& v) { return !v.empty(); }, 10s);
  ASSERT_EQ(out.size(), 1U) << lenient.stderr_text();
  EXPECT_EQ(dds::get_string(out[0]->reason), "no model for thinning whorl 1 epoch 1");
  const auto st = lenient.stop();
  EXPECT_EQ(st.code, 0) << lenient.stderr_text();
}
