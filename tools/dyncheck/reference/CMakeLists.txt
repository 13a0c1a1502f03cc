# pinocchio-mimic-reference: not part of the project's build (CI has no Pinocchio). Built by hand against
# the Pinocchio 3.7 that shared/anchors/setup.sh installs:
#   cmake -S tools/dyncheck/reference -B /tmp/mimic-reference -DCMAKE_PREFIX_PATH=/tmp/anchors/install
#   cmake --build /tmp/mimic-reference
cmake_minimum_required(VERSION 3.16)
project(pinocchio_mimic_reference CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(pinocchio REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
add_executable(pinocchio-mimic-reference pinocchio_mimic_reference.cpp)
target_compile_options(pinocchio-mimic-reference PRIVATE -Wall -Wextra)
target_link_libraries(pinocchio-mimic-reference PRIVATE pinocchio::pinocchio nlohmann_json::nlohmann_json ${urdfdom_LIBRARIES} tinyxml2::tinyxml2)
set_target_properties(pinocchio-mimic-reference PROPERTIES BUILD_RPATH "${CMAKE_PREFIX_PATH}/lib")
