umbra_add_library(recon
  SOURCES
    backprojection.cpp
    evaluate.cpp
    fft.cpp
    fk.cpp
    lct.cpp
    marching_cubes.cpp
    method.cpp
    method_run.cpp
    outputs.cpp
    phasor.cpp
    preprocess.cpp
    surface.cpp
    time_profile.cpp
    diagnose/albedo.cpp
    diagnose/diagnose.cpp
    diagnose/effect_fit.cpp
    diagnose/forward_model.cpp
    diagnose/geometry_similarity.cpp
    diagnose/locate.cpp
    diagnose/reduce_capture.cpp
    diagnose/report_files.cpp
    diagnose/sensor_effects.cpp
    diagnose/transport_effects.cpp
    synthesis/blob_field.cpp
    synthesis/blob_split.cpp
    synthesis/first_return_seeds.cpp
    synthesis/front_of_field.cpp
    synthesis/level_set_mesh.cpp
    synthesis/rim_pruning.cpp
    synthesis/sensor_estimate.cpp
    synthesis/synthesis_method.cpp
    synthesis/synthesis_objective.cpp
  # DESIGN.md section 1: recon uses sim's renderer as its forward model (synthesis).
  PUBLIC_DEPS umbra_core umbra_sim
  PRIVATE_DEPS umbra_fftw OpenMP::OpenMP_CXX Ceres::ceres
)
