chaintune_module(model
  SOURCES src/target.cc src/disturbance.cc src/plant.cc src/fields.cc
  DEPS chaintune::kernel Eigen3::Eigen)
