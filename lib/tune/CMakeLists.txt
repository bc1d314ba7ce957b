chaintune_module(tune
  SOURCES src/front.cc src/lower_bound.cc src/objective.cc src/options.cc src/population.cc src/scenario.cc src/search.cc
          src/tuner.cc src/summary.cc
  DEPS chaintune::verify NLopt::nlopt_cxx Eigen3::Eigen)
