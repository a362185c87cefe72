# reports/: the report generators (Markdown + SVG) beside the committed reports they write, and
# what they are made of: the SVG chart writer, files written whole or not at all, number text,
# the episode records of `stoft sim`/`stoft sweep`, the accuracy sweep's files, the solver
# comparison, the bench loop, the paper report and the runtime's acceptance runs. No
# command-line parsing (cli/ does it).
#
# The problem files (JSON/YAML kick specs, problem sets, references) and the seeded dataset
# generator live here too rather than in a target of their own: every report reads them, and so
# do the CLI and the tests, while nothing below reports/ may (planners/ must not parse files);
# one more target would add an install/export entry without a user that needs it apart.
stoft_layer(reports
  SOURCES
    src/atomic_output.cpp
    src/number_text.cpp
    src/svg_plot.cpp
    src/problem_io.cpp
    src/kick_dataset.cpp
    src/bench.cpp
    src/solver_comparison.cpp
    src/comparison_report.cpp
    src/episode_records.cpp
    src/sweep_report.cpp
    src/sweep_files.cpp
    src/grid_sweep.cpp
    src/svg_heatmap.cpp
    src/kick_report.cpp
    src/paper_report.cpp
    src/paper_experiments.cpp
    src/paper_robot.cpp
    src/runtime_report.cpp
    src/runtime_report_markdown.cpp
    src/command_config.cpp
    src/config_record.cpp
    src/frame_io.cpp
  DEPS stoft::config stoft::sim stoft::control stoft::planners stoft::solvers nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp)
