# Host tools of the CAN protocol: the generator of docs/protocol.md and docs/superball.dbc, and a
# DBC-driven candump decoder. Host code (exceptions, std::regex); the firmware never links it.
add_library(sb_protocol_tools STATIC
  bus_names.cpp
  candump_decoder.cpp
  dbc.cpp
  dbc_text.cpp
  dbc_writer.cpp
  drive_bus_dbc.cpp
  drive_bus_doc.cpp
  protocol_doc.cpp
  value_tables.cpp
)
superball_defaults(sb_protocol_tools)
target_include_directories(sb_protocol_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_protocol_tools PUBLIC sb_firmware)

add_executable(superball-protocol-gen main.cpp)
superball_defaults(superball-protocol-gen)
target_link_libraries(superball-protocol-gen PRIVATE sb_protocol_tools CLI11::CLI11)

# Regenerates the committed files in the source tree; a test (tests/protocol) fails when they are
# stale, so run this after changing firmware/protocol/message_table.hpp and commit the result.
add_custom_target(protocol-docs
  COMMAND superball-protocol-gen generate --doc ${PROJECT_SOURCE_DIR}/docs/protocol.md
          --dbc ${PROJECT_SOURCE_DIR}/docs/superball.dbc
          --drive-dbc ${PROJECT_SOURCE_DIR}/docs/drive_bus.dbc
  DEPENDS superball-protocol-gen
  COMMENT "Regenerating docs/protocol.md and docs/superball.dbc from the CAN table"
  VERBATIM)
