#include "chaintune/io/pipeline.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/sweep.h"
#include "chaintune/model/fields.h"
#include "chaintune/sim/study_fields.h"

namespace chaintune::io {

std::vector<FieldTable> field_tables() {
  const sim::Study study;
  const control::Theorem5Gains paper = control::Theorem5Gains::paper();
  auto of = [](auto list) { return fields_markdown(list); };
  std::vector<FieldTable> out = {
      {"simulation", of(sim::simulation_fields())},
      {"initial", fields_markdown(sim::initial_fields(), {study.initial})},
      {"target.type", of(model::target_type_fields())},
      {"target", fields_markdown(sim::target_margin_fields(), {study})},
      {"target.constant_velocity", of(model::fields(model::ConstantVelocityTarget{}))},
      {"target.sinusoid", of(model::fields(model::SinusoidTarget{}))},
      {"target.lane_change", of(model::fields(model::LaneChangeTarget{}))},
      {"target.csv", of(model::fields(model::CsvTarget{}))},
      {"disturbance.type", of(model::disturbance_type_fields())},
      {"disturbance.constant", of(model::fields(model::ConstantDisturbance{}))},
      {"disturbance.sine", of(model::fields(model::SineDisturbance{}))},
      {"disturbance.multisine", of(model::fields(model::MultisineDisturbance{}))},
      {"disturbance.slope_limited", of(model::fields(model::SlopeLimitedDisturbance{}))},
      {"disturbance.noise", of(model::fields(model::NoiseDisturbance{}))},
      {"controller", fields_markdown(sim::controller_fields(), {study})},
      {"controller.degree", of(control::degree_fields())},
      {"controller.sub", fields_markdown(control::subsystem_fields(), {paper.sub1, paper.sub2})},
      {"actuator", fields_markdown(sim::actuator_fields(), {study})},
      {"metrics", of(sim::metrics_fields())},
      {"imperfections", of(sim::imperfections_fields())},
      {"verify", of(verify::verify_fields())},
      {"verify.printed", of(verify::printed_fields())},
      {"verify.printed.sub", of(verify::printed_subsystem_fields())},
      {"tune", of(tune::tune_fields())},
      {"tune.adversary", of(tune::adversary_fields())},
      {"tune.sampled", of(tune::sampled_fields())},
      {"tune.front", of(tune::front_fields())},
      {"montecarlo", of(montecarlo::montecarlo_fields())},
      {"pipeline", of(pipeline_fields())},
      {"montecarlo.dist", of(montecarlo::distribution_kind_fields())},
      {"montecarlo.dist.uniform", fields_markdown(montecarlo::distribution_fields(montecarlo::Kind::kUniform),
                                                   {montecarlo::distribution_defaults(montecarlo::Kind::kUniform)})},
      {"montecarlo.dist.normal", fields_markdown(montecarlo::distribution_fields(montecarlo::Kind::kNormal),
                                                  {montecarlo::distribution_defaults(montecarlo::Kind::kNormal)})},
      {"montecarlo.dist.truncated_normal",
       fields_markdown(montecarlo::distribution_fields(montecarlo::Kind::kTruncatedNormal),
                       {montecarlo::distribution_defaults(montecarlo::Kind::kTruncatedNormal)})},
      {"montecarlo.dist.choice", fields_markdown(montecarlo::distribution_fields(montecarlo::Kind::kChoice),
                                                  {montecarlo::distribution_defaults(montecarlo::Kind::kChoice)})},
  };
  for (FieldTable& t : sweep_field_tables()) out.push_back(std::move(t));
  return out;
}

}  // namespace chaintune::io
