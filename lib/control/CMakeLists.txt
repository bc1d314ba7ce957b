chaintune_module(control
  SOURCES src/gains.cc src/ism.cc src/lemma4.cc src/theorem5.cc
  DEPS chaintune::model)
