# The programs' shell: what every program of the project shares.
#   iiwa_shell      : the real-time options, run length, rate and report options (options.hpp), stop signals,
#                     exit codes, the report writer, the parsers of numbers, addresses and fault specs, the
#                     task file with the built-in robot/tasks/pick_place.yaml (task_file.hpp)
#   iiwa_sim_task   : the task file as a program that simulates reads it (+ the sim and push sections)
#   iiwa_heap_count : the heap-allocation counter of the real-time programs (the link wraps the allocator)
set(IIWA_DEFAULT_TASK_FILE ${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml)
set(IIWA_GENERATED_SHELL_DIR ${CMAKE_BINARY_DIR}/generated/shell)
add_custom_command(
  OUTPUT ${IIWA_GENERATED_SHELL_DIR}/default_task.hpp
  COMMAND ${CMAKE_COMMAND} -DIN=${IIWA_DEFAULT_TASK_FILE} -DOUT=${IIWA_GENERATED_SHELL_DIR}/default_task.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${IIWA_DEFAULT_TASK_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding robot/tasks/pick_place.yaml")

add_library(iiwa_shell STATIC
  src/exit_code.cpp src/stop_signal.cpp src/options.cpp src/report_file.cpp src/parse.cpp src/fault_spec.cpp
  src/task_file.cpp src/task_options.cpp src/node_worker.cpp ${IIWA_GENERATED_SHELL_DIR}/default_task.hpp)
target_include_directories(iiwa_shell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${IIWA_GENERATED_SHELL_DIR})
target_link_libraries(iiwa_shell PUBLIC iiwa_control_config iiwa_loop iiwa_rt CLI11::CLI11 nlohmann_json::nlohmann_json)

add_library(iiwa_sim_task STATIC src/program_task.cpp)
target_link_libraries(iiwa_sim_task PUBLIC iiwa_shell iiwa_sim)

# Outside every ISA path (cmake/isa_paths.cmake): compiled for the baseline x86-64, which every CPU runs.
# iiwa_isa_choice: the rule (tested alone); iiwa_isa_dispatch: `main` of a program with its paths.
add_library(iiwa_isa_choice STATIC src/isa_choice.cpp)
target_include_directories(iiwa_isa_choice PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_isa_choice PRIVATE iiwa_loop)  # shell/exit_code.hpp includes loop/report.hpp
target_compile_options(iiwa_isa_choice PRIVATE -march=x86-64 -mtune=generic)
# The dispatcher moves the code pages before either path runs: its own copy of rt's code_pages.cpp, outside the paths.
add_library(iiwa_isa_dispatch STATIC src/isa_dispatch.cpp ${CMAKE_SOURCE_DIR}/rt/src/code_pages.cpp)
target_include_directories(iiwa_isa_dispatch PRIVATE ${CMAKE_SOURCE_DIR}/rt/include)
target_link_libraries(iiwa_isa_dispatch PRIVATE iiwa_isa_choice iiwa_loop)
target_compile_options(iiwa_isa_dispatch PRIVATE -march=x86-64 -mtune=generic)
target_compile_definitions(iiwa_isa_dispatch PRIVATE IIWA_VERSION="${PROJECT_VERSION}")

add_library(iiwa_heap_count STATIC src/heap_count.cpp)
target_compile_options(iiwa_heap_count PRIVATE -march=x86-64 -mtune=generic)
target_include_directories(iiwa_heap_count PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_options(iiwa_heap_count INTERFACE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=aligned_alloc -Wl,--wrap=posix_memalign
  -Wl,--wrap=memalign -Wl,--wrap=valloc -Wl,--wrap=pvalloc)
