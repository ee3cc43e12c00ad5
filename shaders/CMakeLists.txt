# GLSL shaders, compiled to SPIR-V by glslc at build time (see src/render).
