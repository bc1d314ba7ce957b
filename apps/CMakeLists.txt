add_executable(chaintune chaintune/main.cc chaintune/simulate_command.cc chaintune/verify_command.cc
               chaintune/progress.cc chaintune/interrupt.cc
               chaintune/tune_command.cc chaintune/figures.cc chaintune/montecarlo_command.cc
               chaintune/report_page.cc)
target_link_libraries(chaintune PRIVATE chaintune::io CLI11::CLI11)
target_compile_definitions(chaintune PRIVATE CHAINTUNE_VERSION="${PROJECT_VERSION}")
