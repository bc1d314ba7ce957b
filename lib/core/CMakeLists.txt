chaintune_module(core SOURCES src/error.cc src/fields.cc)
