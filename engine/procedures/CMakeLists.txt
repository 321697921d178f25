catra_library(catra_engine_procedures engine/procedures
  SOURCES strategy.cpp paper_strategy.cpp pupil_search.cpp ascending_contrast.cpp adjustment_method.cpp quest_method.cpp map_assembly.cpp bayes_strategy.cpp bayes_model.cpp bayes_link.cpp bayes_lens_model.cpp bayes_miss_check.cpp bayes_stopping.cpp bayes_candidates.cpp bayes_covering.cpp information_bound.cpp bayes_eye_offset.cpp uniform_lens_hypothesis.cpp
  DEPS catra_engine_core catra_engine_optics catra_planner)
