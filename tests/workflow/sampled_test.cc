// The tuner's sampled scenarios: a stream of their own, keyed by the tune seed, and each the
// Monte Carlo sample of that class drawn alone.

#include "chaintune/workflow/sampled.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace chaintune::workflow {
namespace {

TEST(TuneSampled, DrawsItsOwnStreamOfTheClass) {
  const std::string robust = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robust_tuning/study.toml";
  const io::StudyTemplate t = io::StudyTemplate::load(robust);
  const io::StudyFile& f = t.nominal();
  ASSERT_TRUE(f.tune && f.montecarlo);
  const montecarlo::Options cls = tune_sampled_class(f, *f.tune);
  EXPECT_EQ(cls.vary.size(), f.montecarlo->vary.size());
  EXPECT_NE(cls.seed, f.montecarlo->seed);  // a stream of its own
  tune::Options other = *f.tune;
  other.seed = 2;
  EXPECT_NE(tune_sampled_class(f, other).seed, cls.seed);  // keyed by the tune seed
  const std::vector<sim::Study> a = sampled_studies(t, *f.tune);
  ASSERT_EQ(a.size(), 256u);
  // Sample j is the Monte Carlo sample j of that stream, drawn alone.
  EXPECT_EQ(tune_sampled_vary_key(f), kMonteCarloVary);  // the study has no [tune.sampled.vary]
  const sim::Study alone = sample_study(t, cls, 5, tune_sampled_vary_key(f)).study;
  EXPECT_EQ(a[5].simulation.control_period, alone.simulation.control_period);
  EXPECT_EQ(a[5].imperfections.noise, alone.imperfections.noise);
  EXPECT_EQ(a[5].tau_max, alone.tau_max);
  EXPECT_NE(a[5].initial.e1, a[6].initial.e1);
}

// A sample the loader refuses is named the same way by every caller: file, the table the class
// is stated in, the sample.
TEST(Sampled, ARefusedSampleNamesTheFileTheTableAndTheSample) {
  const std::string robust = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robust_tuning/study.toml";
  const io::StudyTemplate t = io::StudyTemplate::load(robust);
  montecarlo::Options cls = tune_sampled_class(t.nominal(), *t.nominal().tune);
  cls.vary = {{"simulation.horizon", montecarlo::Distribution::uniform(-2.0, -1.0)}};
  try {
    (void)sample_study(t, cls, 3, "tune.sampled.vary");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(robust + ": tune.sampled.vary: sample 3 makes a study the loader refuses"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("simulation.horizon"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace chaintune::workflow
