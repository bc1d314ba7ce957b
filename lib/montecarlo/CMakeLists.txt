chaintune_module(montecarlo
  SOURCES src/engine.cc src/statistics.cc
  DEPS chaintune::verify TBB::tbb)
