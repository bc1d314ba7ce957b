add_executable(chaintune chaintune/main.cc chaintune/cli.cc chaintune/progress.cc chaintune/interrupt.cc
               chaintune/mpi_world.cc chaintune/simulate_command.cc chaintune/tune_command.cc
               chaintune/montecarlo_command.cc chaintune/pipeline_command.cc)
target_link_libraries(chaintune PRIVATE chaintune::workflow CLI11::CLI11)
target_compile_definitions(chaintune PRIVATE CHAINTUNE_VERSION="${PROJECT_VERSION}")

# The multi-machine mode of montecarlo: Debian's OpenMPI when installed (libopenmpi-dev), off
# otherwise (then montecarlo runs as one process, with oneTBB inside).
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_compile_definitions(chaintune PRIVATE CHAINTUNE_WITH_MPI)
  target_link_libraries(chaintune PRIVATE MPI::MPI_CXX)
  message(STATUS "chaintune: montecarlo with MPI (${MPI_CXX_LIBRARY_VERSION_STRING})")
endif()
