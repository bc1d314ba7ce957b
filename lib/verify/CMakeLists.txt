chaintune_module(verify
  SOURCES src/check.cc src/routh.cc src/power_fit.cc src/probes.cc src/a_priori.cc
          src/a_posteriori.cc src/printed.cc src/verifier.cc src/band_scaling.cc
  DEPS chaintune::sim Ceres::ceres TBB::tbb)
