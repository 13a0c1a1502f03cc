# iiwa_fri: KUKA FRI over UDP at protocol level, versions 1.15, 2.5 and 2.7. The nanopb C code of
# proto/fri_<version>.proto is generated at build time into the build tree (never committed) with
# Debian's nanopb generator, run by IIWA_PYTHON (/usr/bin/python3 has python3-protobuf).
find_package(nanopb CONFIG REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/nanopb)
# zlib's crc32 for the 2.7 frame; the static archive, since the product binaries are fully static.
set(ZLIB_USE_STATIC_LIBS ON)
find_package(ZLIB REQUIRED)

set(FRI_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/proto)
set(FRI_GEN_DIR ${CMAKE_BINARY_DIR}/generated/fri)
set(FRI_VERSIONS 1_15 2_5 2_7)
find_program(NANOPB_GENERATOR nanopb_generator.py PATHS /usr/bin REQUIRED)
find_program(PROTOC protoc REQUIRED)

set(FRI_GEN_SOURCES)
foreach(v ${FRI_VERSIONS})
  add_custom_command(
    OUTPUT ${FRI_GEN_DIR}/fri_${v}.pb.c ${FRI_GEN_DIR}/fri_${v}.pb.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${FRI_GEN_DIR}
    COMMAND ${IIWA_PYTHON} ${NANOPB_GENERATOR} -q -I ${FRI_PROTO_DIR} -D ${FRI_GEN_DIR}
            -f ${FRI_PROTO_DIR}/fri_${v}.options fri_${v}.proto
    DEPENDS ${FRI_PROTO_DIR}/fri_${v}.proto ${FRI_PROTO_DIR}/fri_${v}.options
    WORKING_DIRECTORY ${FRI_PROTO_DIR}
    COMMENT "nanopb: fri_${v}.proto"
    VERBATIM)
  list(APPEND FRI_GEN_SOURCES ${FRI_GEN_DIR}/fri_${v}.pb.c)
endforeach()

enable_language(C)
add_library(iiwa_fri STATIC
  src/protocol.cpp
  src/version.cpp
  src/messages.cpp
  src/framing.cpp
  src/codec.cpp
  src/codec_1_15.cpp
  src/codec_2_5.cpp
  src/codec_2_7.cpp
  src/peer.cpp
  src/udp.cpp
  src/client_session.cpp
  src/robot_session.cpp
  ${FRI_GEN_SOURCES})
target_include_directories(iiwa_fri PUBLIC include PRIVATE ${FRI_GEN_DIR})
# The static archives (the product binaries are linked fully static).
target_link_libraries(iiwa_fri PRIVATE nanopb::protobuf-nanopb-static ZLIB::ZLIB)
set_source_files_properties(${FRI_GEN_SOURCES} PROPERTIES GENERATED TRUE)
