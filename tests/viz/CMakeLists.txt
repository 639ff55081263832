if(NOT TARGET cpatch::viz)
  return()
endif()
# libpng directly too: the PNG round trip reads files back with libpng itself.
find_package(PNG REQUIRED)
cpatch_add_gtest(viz_test
  SOURCES image_test.cpp raster_test.cpp draw_test.cpp png_test.cpp ply_test.cpp overlay_test.cpp
  LIBS cpatch::viz PNG::PNG
  LABELS viz)
