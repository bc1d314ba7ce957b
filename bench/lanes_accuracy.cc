// How close the lanes engine comes to the scalar path, against how far the scalar path itself
// moves when every power, sine and cosine it takes is 1 ulp larger: N random studies of the lanes tests (five
// structures: sine, multisine with the implicit sign, noise with Remark 7, slope-limited with
// Remark 7 and the implicit sign, lane change), plus the paper study; or (with "robustness")
// the first N samples of studies/robustness, the class a user's Monte Carlo draws, every
// imperfection included. Writes one CSV row per study; scripts/plot-lanes.sh draws it.
//
//   chaintune_lanes_accuracy OUT.csv [N] [robustness]

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "chaintune/io/study_file.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/sim/batch.h"
#include "sim/lanes_test_studies.h"

int main(int argc, char** argv) {
  using namespace chaintune::sim;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.csv [N]\n", argv[0]);
    return 2;
  }
  const std::size_t n = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 400;
  const bool robustness = argc > 3 && std::string(argv[3]) == "robustness";
  std::vector<Study> studies;
  if (robustness) {
    const auto base = chaintune::io::StudyTemplate::load(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robustness/study.toml");
    const chaintune::montecarlo::Options o = *base.nominal().montecarlo;
    std::vector<std::string> keys;
    for (const auto& v : o.vary) keys.push_back(v.key);
    for (std::size_t i = 0; i < n; ++i)
      studies.push_back(base.with(keys, chaintune::montecarlo::draws(o, static_cast<long>(i))).study);
  } else {
    studies = random_studies(n);
    studies.push_back(paper_study());
  }
  std::vector<Study> scalar = studies;
  for (Study& s : scalar) s.simulation.engine = Engine::kScalar;
  BatchOptions nudged;
  nudged.lane_maths = LaneMaths::kScalarNudged;
  const auto a = simulate_batch(scalar);
  const auto lanes = simulate_batch(studies);
  const auto ulp = simulate_batch(studies, nudged);
  std::ofstream out(argv[1]);
  out << "study,structure,status_scalar,status_lanes,settling_diff_lanes,settling_diff_ulp,"
         "peak_rel_lanes,peak_rel_ulp,itae_rel_lanes,itae_rel_ulp,departure_lanes,departure_ulp\n";
  int within = 0, sensitive = 0, same_status = 0;
  for (std::size_t i = 0; i < studies.size(); ++i) {
    auto settling_diff = [&](const RunSummary& r) {
      double d = 0.0;
      for (std::size_t k = 0; k < 2; ++k)
        if (r.sub[k].settling_time && a[i].sub[k].settling_time)
          d = std::max(d, std::fabs(*r.sub[k].settling_time - *a[i].sub[k].settling_time));
      return d;
    };
    auto worst_rel = [&](const RunSummary& r, bool peak) {
      double d = 0.0;
      for (std::size_t k = 0; k < 2; ++k)
        d = std::max(d, peak ? rel(r.sub[k].peak_torque, a[i].sub[k].peak_torque) : rel(r.sub[k].itae, a[i].sub[k].itae));
      return d;
    };
    const double dl = departure(lanes[i], a[i]), du = departure(ulp[i], a[i]);
    same_status += std::string(status(lanes[i])) == status(a[i]);
    within += dl <= 1.0;
    sensitive += dl > 1.0 && dl <= 10.0 * du;
    const std::string structure = robustness ? "robustness" : i == n ? "paper" : std::to_string(i % 5);
    char row[512];
    std::snprintf(row, sizeof row, "%zu,%s,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", i, structure.c_str(),
                  status(a[i]), status(lanes[i]), settling_diff(lanes[i]), settling_diff(ulp[i]),
                  worst_rel(lanes[i], true), worst_rel(ulp[i], true), worst_rel(lanes[i], false),
                  worst_rel(ulp[i], false), dl, du);
    out << row;
  }
  std::printf("%zu studies on %s: same status %d, within the bounds %d, beyond them but within 10 times "
              "what 1 ulp of the scalar path's pow, sin and cos does %d, beyond that %zu\n",
              studies.size(), lanes_label().c_str(), same_status, within, sensitive,
              studies.size() - static_cast<std::size_t>(within + sensitive));
  return 0;
}
