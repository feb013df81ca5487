# The planner in layers; includes name the layer ("model/task_file.h").
#   model/   the task model: arm and task files, the task path, the core's model math in Eigen
#            types, initial configurations, the environment and link clearances (CGAL). The simulator links this layer only.
#   local/   local planning: velocity solver, instantaneous planner, self-motion tracer,
#            boundary edges, bi-directional planner, path deformation (NLopt).
#   global/  global planning: multi-start, the 3R chart, roadmaps (chart or traced self-motions),
#            the bifurcation-branch algorithm.
#   export/  plans for the runtime: the knots of the LCM plan file, read back and played by the
#            runtime's own plan store and player (firmware/rt).
#   cli/     pcc-plan: arguments, summaries, output files.
add_library(pcc_model STATIC
  model/arm_file.cc model/clearance.cc model/environment.cc model/geometry.cc model/initial_config.cc model/model.cc model/spline.cc model/task_file.cc model/task_path.cc
  model/yaml_fields.cc)
target_include_directories(pcc_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcc_model PUBLIC pcc_core Eigen3::Eigen yaml-cpp PRIVATE CGAL::CGAL)
target_compile_options(pcc_model PRIVATE ${PCC_WARNINGS})

add_library(pcc_planner STATIC
  local/bidirectional.cc local/boundary_edge.cc local/instantaneous.cc local/null_space_deformation.cc local/path_deformation.cc
  local/self_motion.cc local/velocity_solver.cc
  global/global_3r.cc global/global_rik3r.cc global/multistart.cc global/optimize.cc global/route_planner.cc global/global_traced.cc global/rik_chart_3r.cc
  global/roadmap_3r.cc global/roadmap_edges_3r.cc global/roadmap_rik3r.cc global/slice_components.cc global/traced_roadmap.cc
  export/plan_export.cc)
target_link_libraries(pcc_planner PUBLIC pcc_model pcc_lcm_types pcc_rt_freestanding pcc_auth PkgConfig::NLOPT PkgConfig::LCM)
target_compile_options(pcc_planner PRIVATE ${PCC_WARNINGS})

# the JSON summaries of results (pcc-plan, the tests and the roadmap benchmark)
add_library(pcc_report STATIC cli/report.cc)
target_link_libraries(pcc_report PUBLIC pcc_planner nlohmann_json::nlohmann_json)
target_compile_options(pcc_report PRIVATE ${PCC_WARNINGS})

add_executable(pcc-plan cli/main.cc cli/check_arm.cc cli/cli_args.cc cli/cli_global_rik.cc cli/cli_output.cc
  cli/output_files.cc)
target_link_libraries(pcc-plan PRIVATE pcc_report pcc_can)
target_compile_options(pcc-plan PRIVATE ${PCC_WARNINGS})
target_compile_definitions(pcc-plan PRIVATE PCC_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools")

file(GLOB planner_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test/*_test.cc)
add_executable(planner_tests ${planner_tests})
target_link_libraries(planner_tests PRIVATE pcc_report pcc_rt GTest::gtest_main)
target_compile_options(planner_tests PRIVATE ${PCC_WARNINGS})
target_compile_definitions(planner_tests PRIVATE PCC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(planner_tests TEST_PREFIX "planner." DISCOVERY_TIMEOUT 60
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
