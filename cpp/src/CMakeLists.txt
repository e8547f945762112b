# The C++ library: one folder per data-flow stage (cpp/src/<stage>/), mirroring cpp/include/fpid/<stage>/.
file(GLOB_RECURSE FPID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(fpid STATIC ${FPID_SOURCES})
add_library(fpid::fpid ALIAS fpid)
target_include_directories(fpid PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>)
target_link_libraries(fpid PUBLIC Eigen3::Eigen Threads::Threads)
# Consumers compile the headers too, and they need C++17 (std::optional).
target_compile_features(fpid PUBLIC cxx_std_17)
target_compile_options(fpid PRIVATE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)
