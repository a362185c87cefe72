# config/: the configuration tree (one schema table per layer's Options structs, the loader,
# grid sweeps). A library of its own above sim/ and below cli/: the tree spans every layer's
# structs, so keeping it here leaves planners/control/solvers/model free of JSON, and YAML
# parsing stays in cli/ (which hands this library JSON). No printing, no command lines.
stoft_layer(config
  SOURCES
    src/schema.cpp
    src/planners_tables.cpp
    src/solvers_tables.cpp
    src/control_tables.cpp
    src/sim_tables.cpp
    src/perception_tables.cpp
    src/run_config.cpp
    src/grid.cpp
  DEPS stoft::sim nlohmann_json::nlohmann_json)
