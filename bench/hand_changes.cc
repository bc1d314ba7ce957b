// Does the nominal tuner beat what an engineer would try by hand? (docs/results.md, "Tuning".)
//
//   chaintune_hand_changes STUDY TUNED.toml OUT.csv [SCENARIOS]
//
// The hand changes: k = -2/7 or the tuned k, with every l_i of both subsystems on the grid
// {0.5, 1, 1.5, 2, 3} (2 x 5^5 = 6250 designs), the rest of the study's gains kept. Each is held
// to the study's rules: Theorem 5's a priori conditions for the class, then the effort rule
// (peak |tau_i| <= tau_max_i without saturation) and the chattering cap on the tuner's
// deterministic W. The admissible ones, and the tuned gains, are then scored on scenarios the
// tuner never saw: W's deterministic part plus SCENARIOS (default 96) random points of both
// adversary families (a Philox stream of its own), worst settling cost over them. A hand change
// also has to meet the effort rule and the cap on those. The CSV lists every admissible design
// with its score, best first; the last line says whether the tuned gains beat them all.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "chaintune/io/study_file.h"
#include "chaintune/sim/batch.h"
#include "chaintune/tune/objective.h"
#include "chaintune/tune/tuner.h"

namespace ct = chaintune;

namespace {

struct Score {
  double worst = 0.0;
  bool admissible = true;  // the tuner's own constraints (effort rule, chattering cap, a_b) hold
  bool gave_up = false;    // a run passed give_up_after: its cost is only known to exceed it
};

// Worst scenario cost of `gains` over `w` and the tuner's constraints on them, by the tuner's
// own evaluation; runs still outside their band after give_up_after stop.
Score score(const ct::sim::Study& study, const ct::control::Theorem5Gains& gains, const std::vector<ct::tune::Scenario>& w,
            const ct::tune::Options& o, double give_up_after = std::numeric_limits<double>::infinity()) {
  const ct::tune::Evaluation e = ct::tune::evaluate(study, gains, w, o, give_up_after);
  return {e.worst_cost, e.feasible(), !e.complete};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: chaintune_hand_changes STUDY TUNED.toml OUT.csv [SCENARIOS]\n");
    return 2;
  }
  try {
    const ct::io::StudyFile file = ct::io::load_study_file(argv[1]);
    const ct::sim::Study tuned = ct::io::load_study(argv[2]);
    const int extra = argc > 4 ? std::stoi(argv[4]) : 96;
    const ct::sim::Study& study = file.study;
    const ct::tune::Options& o = *file.tune;

    // Unseen scenarios: W's deterministic part and random points of both families.
    const std::vector<ct::tune::Scenario> w = ct::tune::deterministic_scenarios(study, o.adversary);
    std::vector<ct::tune::Scenario> fresh = w;
    std::mt19937_64 rng(0x68616e64ULL);  // "hand": not a stream the tuner uses
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int j = 0; j < extra; ++j) {
      const auto family = j % 2 == 0 ? ct::tune::Family::kSlopeLimited : ct::tune::Family::kMultisine;
      const ct::tune::AdversarySpace space = ct::tune::adversary_space(study, o, family);
      std::vector<double> theta(static_cast<std::size_t>(space.dimension()));
      for (double& t : theta) t = u(rng);
      fresh.push_back(space.scenario(theta, "unseen " + std::to_string(j)));
    }

    const Score t_w = score(study, tuned.gains, w, o), t_fresh = score(study, tuned.gains, fresh, o);
    // A hand change beats the tuned gains when its worst over the unseen scenarios is lower. Its
    // worst over W alone is a lower bound of that (W is part of them), and runs are given up
    // once they pass the tuned gains' worst: what is given up cannot beat it.
    const double bar = t_fresh.worst;
    const std::vector<double> grid = {0.5, 1.0, 1.5, 2.0, 3.0};
    struct Row {
      double k;
      std::array<double, 5> l;
      double worst_w, worst_fresh;
    };
    std::vector<Row> rows;  // admissible hand changes that reach below the bar on W
    long tried = 0, a_priori = 0, slower_on_w = 0, inadmissible = 0;
    for (double k : {-2.0 / 7.0, tuned.gains.k()}) {
      for (int m = 0; m < 3125; ++m) {
        std::array<double, 5> l{};
        for (int i = 0, x = m; i < 5; ++i, x /= 5) l[static_cast<std::size_t>(i)] = grid[static_cast<std::size_t>(x % 5)];
        ++tried;
        ct::control::Theorem5Gains g = study.gains;
        ct::control::set_gain(g, "k", k);
        for (int i = 0; i < 2; ++i) ct::control::set_gain(g, "sub1.l" + std::to_string(i + 1), l[static_cast<std::size_t>(i)]);
        for (int i = 0; i < 3; ++i) ct::control::set_gain(g, "sub2.l" + std::to_string(i + 1), l[static_cast<std::size_t>(2 + i)]);
        if (o.theorem_constraints && !ct::tune::a_priori_violations(study, g, o.adversary).empty()) continue;
        ++a_priori;  // (evaluate() checks them again; counted here to report how many pass)
        const Score on_w = score(study, g, w, o, bar);
        if (on_w.gave_up || on_w.worst >= bar) {
          ++slower_on_w;
          continue;
        }
        if (!on_w.admissible) {
          ++inadmissible;
          continue;
        }
        const Score on_fresh = score(study, g, fresh, o);
        if (!on_fresh.admissible) {
          ++inadmissible;
          continue;
        }
        rows.push_back({k, l, on_w.worst, on_fresh.worst});
      }
    }
    std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.worst_fresh < b.worst_fresh; });

    std::ofstream out(argv[3]);
    out << "# hand changes of the l_i (grid 0.5 1 1.5 2 3; k = -2/7 or the tuned k): " << tried << " tried, " << a_priori
        << " meet the a priori conditions; of those " << slower_on_w << " are slower than the tuned gains on W alone, "
        << inadmissible << " break the effort rule or the chattering cap, and " << rows.size() << " are scored on the "
        << fresh.size() << " unseen scenarios below\n";
    out << "k,sub1.l1,sub1.l2,sub2.l1,sub2.l2,sub2.l3,worst_cost_w,worst_cost_unseen\n";
    char b[256];
    std::snprintf(b, sizeof b, "tuned,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", tuned.gains.sub1.l[0], tuned.gains.sub1.l[1],
                  tuned.gains.sub2.l[0], tuned.gains.sub2.l[1], tuned.gains.sub2.l[2], t_w.worst, t_fresh.worst);
    out << b;
    for (const Row& r : rows) {
      std::snprintf(b, sizeof b, "%.6g,%g,%g,%g,%g,%g,%.6g,%.6g\n", r.k, r.l[0], r.l[1], r.l[2], r.l[3], r.l[4],
                    r.worst_w, r.worst_fresh);
      out << b;
    }
    const bool beats = t_fresh.admissible && (rows.empty() || t_fresh.worst < rows.front().worst_fresh);
    const std::string best =
        rows.empty() ? "none reaches below it on W" : std::to_string(rows.front().worst_fresh) + " s";
    std::snprintf(b, sizeof b, "# tuned: %.3f s on the %zu unseen scenarios%s; best admissible hand change: %s\n",
                  t_fresh.worst, fresh.size(), t_fresh.admissible ? "" : " (breaks the effort rule there)", best.c_str());
    out << b << (beats ? "# the tuned gains beat every admissible hand change\n"
                       : "# a hand change beats the tuned gains\n");
    std::fputs(b, stdout);
    std::puts(beats ? "the tuned gains beat every admissible hand change" : "a hand change beats the tuned gains");
    return beats ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chaintune_hand_changes: %s\n", e.what());
    return 2;
  }
}
