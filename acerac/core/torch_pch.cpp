// The unit that builds the precompiled LibTorch header (acerac/CMakeLists.txt); it has no code.
