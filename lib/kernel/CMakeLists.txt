# Header-only: the closed loop's arithmetic written once over a number type (loop-inl.h).
add_library(chaintune_kernel INTERFACE)
add_library(chaintune::kernel ALIAS chaintune_kernel)
target_include_directories(chaintune_kernel INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(chaintune_kernel INTERFACE chaintune::core)
