# Post-processing of run outputs (wrinkles now; the motion analysis of chapters 6-7 next).
# May use geometry/ (and io/ once it exists); the solvers use neither.
add_library(capsim_analysis wrinkles.cpp)
target_include_directories(capsim_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(capsim_analysis PUBLIC capsim::geometry PRIVATE nlohmann_json::nlohmann_json)
add_library(capsim::analysis ALIAS capsim_analysis)
