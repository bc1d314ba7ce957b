chaintune_module(io
  SOURCES src/toml_reader.cc src/fields_io.cc src/field_tables.cc src/study_loader.cc src/study_overrides.cc src/study_sections.cc src/study_writer.cc src/outputs.cc src/verify_report.cc
          src/tune_report.cc src/montecarlo_report.cc src/sweep.cc src/pipeline.cc src/document.cc src/target_csv.cc src/results_json.cc src/pipeline_report.cc src/columns.cc src/csv_columns.cc src/words.cc
  DEPS chaintune::sim chaintune::verify chaintune::tune chaintune::montecarlo tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
