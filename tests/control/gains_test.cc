// The gains type keeps its invariants: one source of truth for k, beta derived from (7) for
// the current k unless explicit, and a flat parameter view that writes through them.

#include "chaintune/control/gains.h"

#include <gtest/gtest.h>

#include <cmath>

#include "chaintune/control/lemma4.h"
#include "chaintune/core/error.h"

namespace chaintune::control {
namespace {

TEST(Theorem5Gains, DerivedBetaFollowsAChangedK) {
  Theorem5Gains g = Theorem5Gains::paper();
  EXPECT_TRUE(g.has_pq());
  EXPECT_NEAR(g.beta(2)[2], 3.0, 1e-14);  // (7) at k = -2/7
  g.set_k(-0.2);
  EXPECT_FALSE(g.has_pq());  // k is now the one source of truth
  // (7) at k = -1/5: r = (1, 4/5, 3/5, 2/5); beta0 = 4/5, beta1 = (9/5)(1)/(4/5) - 1 = 5/4,
  // beta2 = (9/4)(4/5)/(3/5) - 1 = 2.
  const std::vector<double> b = g.beta(2);
  EXPECT_NEAR(b[0], 0.8, 1e-15);
  EXPECT_NEAR(b[1], 1.25, 1e-15);
  EXPECT_NEAR(b[2], 2.0, 1e-14);
  EXPECT_EQ(g.beta(1), Lemma4Chain::beta_from_relation(2, -0.2));
  g.set_pq(3, 5);
  EXPECT_DOUBLE_EQ(g.k(), -0.4);
  EXPECT_EQ(g.p(), 3);
}

TEST(Theorem5Gains, ExplicitBetaIsKeptWhenKChanges) {
  Theorem5Gains g = Theorem5Gains::paper();
  g.sub2.beta = std::vector<double>{0.7, 1.4, 1.0};
  g.set_k(-0.1);
  EXPECT_EQ(g.beta(2), (std::vector<double>{0.7, 1.4, 1.0}));
  EXPECT_TRUE(g.beta_explicit(2));
  EXPECT_FALSE(g.beta_explicit(1));
}

TEST(Theorem5Gains, ValidateNamesTheKey) {
  Theorem5Gains g = Theorem5Gains::paper();
  EXPECT_NO_THROW(g.validate());
  g.sub1.l = {1.0, 2.0, 3.0};
  try {
    g.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "<study>: controller.sub1.l: expected 2 entries, got 3 entries");
  }
  g = Theorem5Gains::paper();
  g.set_k(-0.5);
  EXPECT_THROW(g.validate(), InputError);
  g = Theorem5Gains::paper();
  g.sub2.delta = NAN;
  EXPECT_THROW(g.validate(), InputError);
  EXPECT_THROW(g.set_pq(0, 7), InputError);
}

TEST(GainParameters, ListEveryScalarAndWriteThroughTheInvariants) {
  Theorem5Gains g = Theorem5Gains::paper();
  const auto params = gain_parameters(g);
  // k, 2 + 4 of subsystem 1, 3 + 4 of subsystem 2 (beta derived: not a parameter).
  ASSERT_EQ(params.size(), 14u);
  EXPECT_EQ(params[0].name, "k");
  EXPECT_FALSE(params[0].log_scale);
  for (const auto& p : params) EXPECT_EQ(get_gain(g, p.name), p.value) << p.name;
  EXPECT_EQ(params[1].name, "sub1.l1");
  EXPECT_TRUE(params[1].log_scale);
  // The flat names, in the list's order, each with its key's domain.
  std::vector<std::string> names;
  for (const auto& p : params) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"k", "sub1.l1", "sub1.l2", "sub1.b", "sub1.a_b", "sub1.a_c", "sub1.delta",
                                             "sub2.l1", "sub2.l2", "sub2.l3", "sub2.b", "sub2.a_b", "sub2.a_c",
                                             "sub2.delta"}));
  EXPECT_EQ(params[0].domain, &Theorem5Gains::k_domain());
  EXPECT_EQ(params[1].domain, find_field(subsystem_fields(), "l"));
  EXPECT_EQ(params[13].domain, find_field(subsystem_fields(), "delta"));

  set_gain(g, "sub2.l3", 3.0);
  EXPECT_EQ(g.sub2.l[2], 3.0);
  set_gain(g, "sub1.a_b", 0.5);
  EXPECT_EQ(g.sub1.K(), 0.5 + 0.5 + 1.0);  // K derived
  set_gain(g, "k", -0.2);
  EXPECT_FALSE(g.has_pq());
  EXPECT_NEAR(g.beta(2)[2], 2.0, 1e-14);

  g.sub1.beta = std::vector<double>{0.8, 1.0};
  EXPECT_EQ(gain_parameters(g).size(), 16u);  // explicit beta becomes a parameter
  EXPECT_EQ(gain_parameters(g)[3].name, "sub1.beta0");
  set_gain(g, "sub1.beta1", 1.25);
  EXPECT_EQ((*g.sub1.beta)[1], 1.25);
  EXPECT_EQ(get_gain(g, "sub1.beta1"), 1.25);
}

TEST(GainParameters, UnknownNamesAndValuesOutsideTheDomainAreRefused) {
  Theorem5Gains g = Theorem5Gains::paper();
  for (const char* bad : {"sub3.b", "sub1.l0", "sub1.l3", "sub2.beta0", "sub1.lx", "sub1.", "K"})
    EXPECT_THROW(set_gain(g, bad, 1.0), InputError) << bad;
  EXPECT_THROW(set_gain(g, "sub1.b", 0.0), InputError);
  EXPECT_THROW(set_gain(g, "sub1.b", INFINITY), InputError);
  EXPECT_THROW(set_gain(g, "k", -0.5), InputError);
  EXPECT_THROW(set_gain(g, "k", 0.1), InputError);
  EXPECT_THROW((void)get_gain(g, "sub1.l9"), InputError);
  EXPECT_EQ(g.sub1.b, Theorem5Gains::paper().sub1.b);  // nothing written by a refused call
}

}  // namespace
}  // namespace chaintune::control
