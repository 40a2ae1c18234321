add_subdirectory(classic)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bullet/CMakeLists.txt)
    add_subdirectory(bullet)
endif()
