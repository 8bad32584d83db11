# Google Benchmark programs, one folder per area; run them from a release build (docs/performance.md).
foreach(dir calib iso9283 drivers daemon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
