# The thesis's metrics (Tables 5-10) over a run of predicted and measured samples (host only).
add_library(busrange_sim_metrics STATIC metrics.cpp)
target_include_directories(busrange_sim_metrics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(busrange_sim_metrics PRIVATE busrange_host_warnings)
