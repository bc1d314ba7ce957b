# Module dependencies point one way: core -> model -> control -> sim -> verify -> tune; io at the side.
add_subdirectory(core)
add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(verify)
add_subdirectory(tune)
add_subdirectory(montecarlo)
add_subdirectory(io)
