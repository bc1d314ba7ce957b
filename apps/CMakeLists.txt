add_executable(chaintune chaintune/main.cc chaintune/simulate_command.cc chaintune/verify_command.cc
               chaintune/progress.cc chaintune/interrupt.cc
               chaintune/tune_command.cc chaintune/figures.cc chaintune/montecarlo_command.cc
               chaintune/report_page.cc chaintune/report_command.cc
               chaintune/mpi_world.cc chaintune/sweep_command.cc chaintune/pipeline_command.cc)
target_link_libraries(chaintune PRIVATE chaintune::io CLI11::CLI11)
target_compile_definitions(chaintune PRIVATE CHAINTUNE_VERSION="${PROJECT_VERSION}")

# The multi-machine mode of montecarlo: Debian's OpenMPI when installed (libopenmpi-dev), off
# otherwise (then montecarlo runs as one process, with oneTBB inside).
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_compile_definitions(chaintune PRIVATE CHAINTUNE_WITH_MPI)
  target_link_libraries(chaintune PRIVATE MPI::MPI_CXX)
  message(STATUS "chaintune: montecarlo with MPI (${MPI_CXX_LIBRARY_VERSION_STRING})")
endif()
