# kiln::probes — spherical maths on images (SH, irradiance, ...); no ray tracing.
kiln_add_module(probes
  SOURCES
    src/cubemap.cpp
    src/dfg.cpp
    src/environment.cpp
    src/io.cpp
    src/irradiance.cpp
    src/sh.cpp
    src/specular.cpp
    src/volume.cpp
  PUBLIC kiln::core glm::glm
  PRIVATE TBB::tbb)
