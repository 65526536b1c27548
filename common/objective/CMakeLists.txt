# The Objective Space as the racing simulator sees it (DESIGN §1): F⁻¹ over a population, the
# segment simulator behind the game trees, genome evaluation (the basis functions over a
# scenario set), the online game-theoretic racer, population.csv, and the constant model of a
# race on one track. No transport, no stage logic.
add_library(gtos_objective STATIC
  evaluation.cc
  online_racer.cc
  population_file.cc
  race_world.cc
  segment_simulator.cc
  space.cc
)
target_link_libraries(gtos_objective PUBLIC gtos_planner gtos_opt gtos_game gtos_nn gtos_core PRIVATE gtos_io gtos_options)
