chaintune_module(sim
  SOURCES src/batch.cc src/metrics.cc src/simulator.cc src/study.cc src/nominal_chain.cc
  DEPS chaintune::control Boost::headers TBB::tbb)
