chaintune_module(workflow
  SOURCES src/simulate.cc src/tune.cc src/montecarlo.cc src/sweep.cc src/sweep_rows.cc src/sampled.cc src/pipeline.cc src/report.cc
          src/figure.cc src/command_figures.cc src/report_page.cc src/checkpoint.cc
  DEPS chaintune::io)
