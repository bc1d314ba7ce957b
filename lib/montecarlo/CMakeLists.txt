chaintune_module(montecarlo
  SOURCES src/engine.cc src/statistics.cc src/summary.cc
  DEPS chaintune::verify TBB::tbb)
