# config/: the configuration tree (one schema table per layer's Options structs, the loader,
# grid sweeps). No printing, no command lines.
#
# Two targets. stoft::schema is the table machinery (schema.h's loader, grid axes, the YAML/JSON
# document reader) and control/'s tables: plain C++ and JSON over control/, which the
# deployable runtime links to read its tree; the runtime must not link sim/ or MuJoCo, and the
# other tables need them (their structs live in sim/ and perception/). stoft::config above sim/
# holds those and the sweep's tree; keeping both out of the layers' own folders leaves
# planners/control/solvers/model free of JSON.
stoft_layer(schema
  SOURCES
    src/schema.cpp
    src/axis.cpp
    src/document.cpp
    src/control_tables.cpp
  DEPS stoft::control stoft::model nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp)

stoft_layer(config
  SOURCES
    src/planners_tables.cpp
    src/problem_table.cpp
    src/solvers_tables.cpp
    src/sim_tables.cpp
    src/perception_tables.cpp
    src/run_config.cpp
    src/grid.cpp
  DEPS stoft::schema stoft::sim nlohmann_json::nlohmann_json)
