# iiwa_fri: KUKA FRI over UDP at protocol level. The nanopb C code for proto/fri_messages.proto
# is generated at build time into the build tree (never committed) with Debian's nanopb
# generator, run by IIWA_PYTHON (/usr/bin/python3 has python3-protobuf).
find_package(nanopb CONFIG REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/nanopb)

set(FRI_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/proto)
set(FRI_GEN_DIR ${CMAKE_BINARY_DIR}/generated/fri)
find_program(NANOPB_GENERATOR nanopb_generator.py PATHS /usr/bin REQUIRED)
find_program(PROTOC protoc REQUIRED)

add_custom_command(
  OUTPUT ${FRI_GEN_DIR}/fri_messages.pb.c ${FRI_GEN_DIR}/fri_messages.pb.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FRI_GEN_DIR}
  COMMAND ${IIWA_PYTHON} ${NANOPB_GENERATOR} -q -I ${FRI_PROTO_DIR} -D ${FRI_GEN_DIR}
          -f ${FRI_PROTO_DIR}/fri_messages.options fri_messages.proto
  DEPENDS ${FRI_PROTO_DIR}/fri_messages.proto ${FRI_PROTO_DIR}/fri_messages.options
  WORKING_DIRECTORY ${FRI_PROTO_DIR}
  COMMENT "nanopb: fri_messages.proto"
  VERBATIM)

enable_language(C)
add_library(iiwa_fri STATIC
  src/protocol.cpp
  src/codec.cpp
  src/peer.cpp
  src/udp.cpp
  src/client_session.cpp
  src/robot_session.cpp
  ${FRI_GEN_DIR}/fri_messages.pb.c)
target_include_directories(iiwa_fri PUBLIC include PRIVATE ${FRI_GEN_DIR})
# The static archive (the product binary is linked fully static).
target_link_libraries(iiwa_fri PRIVATE nanopb::protobuf-nanopb-static)
set_source_files_properties(${FRI_GEN_DIR}/fri_messages.pb.c PROPERTIES GENERATED TRUE)

