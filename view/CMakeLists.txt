# mapless_view: views of a run in the formats robotics tools open. The Foxglove channels of a
# frame (scene), the MCAP writer and the Foxglove WebSocket server with the page it serves. No
# middleware here: mapless-view (dds/) feeds it from DDS, `mapless eval --mcap` from the world.
find_package(ZLIB REQUIRED)  # CRC32 of MCAP records
find_path(MAPLESS_WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)  # header-only, on standalone Asio
find_path(MAPLESS_ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(Threads REQUIRED)

# The page (view/page/) is compiled in, so that the binary serves it with nothing installed.
set(MAPLESS_PAGE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html)
set(MAPLESS_PAGE_CPP ${CMAKE_CURRENT_BINARY_DIR}/page_assets.cpp)
add_custom_command(OUTPUT ${MAPLESS_PAGE_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${MAPLESS_PAGE_CPP} -DFILES="${MAPLESS_PAGE_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${MAPLESS_PAGE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the view's page")

add_library(mapless_view STATIC
  src/mcap_writer.cpp
  src/scene.cpp
  src/ws_server.cpp
  ${MAPLESS_PAGE_CPP}
)
target_include_directories(mapless_view PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(mapless_view SYSTEM PRIVATE ${MAPLESS_WEBSOCKETPP_INCLUDE_DIR} ${MAPLESS_ASIO_INCLUDE_DIR})
target_compile_definitions(mapless_view PRIVATE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
# websocketpp 0.8 (Debian 12) uses constructs C++20 removed: its one file is C++17.
set_source_files_properties(src/ws_server.cpp PROPERTIES COMPILE_OPTIONS -std=c++17)
target_link_libraries(mapless_view
  PUBLIC mapless_simulator mapless_foxglove_proto nlohmann_json::nlohmann_json
  PRIVATE mapless_warnings ZLIB::ZLIB Threads::Threads)
