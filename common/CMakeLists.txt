# mapless_common: status and error policy, random numbers, shared sizes, experiment config.
add_library(mapless_common STATIC
  src/args.cpp
  src/config.cpp
)
target_include_directories(mapless_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapless_common PUBLIC mapless_proto PRIVATE mapless_warnings)
