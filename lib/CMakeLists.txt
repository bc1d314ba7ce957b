# Module dependencies point one way: core -> model -> control -> sim; io at the side.
add_subdirectory(core)
add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(io)
