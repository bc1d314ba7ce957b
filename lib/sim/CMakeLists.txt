chaintune_module(sim
  SOURCES src/batch.cc src/lanes.cc src/lanes_plan.cc src/metrics.cc src/simulator.cc src/study.cc src/study_fields.cc
          src/nominal_chain.cc src/pow_table.cc
  DEPS chaintune::control Boost::headers TBB::tbb hwy::hwy)
# lanes.cc is compiled once per SIMD target by Highway (foreach_target.h) and finds itself by
# its own name.
target_include_directories(chaintune_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# SSSE3 adds nothing for double over the baseline; AVX3, AVX2, SSE4 and the scalar fallback stay.
set_source_files_properties(src/lanes.cc PROPERTIES COMPILE_DEFINITIONS "HWY_DISABLED_TARGETS=HWY_SSSE3")
