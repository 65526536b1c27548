# The Objective Space as the racing simulator sees it (docs/method.md#the-objective-space).
# gtos_space: the space itself — its units and scale, F⁻¹ over a population, population.csv and
# the racer bundle — with no simulator or planner code (it includes only the planner's header of
# θ's names and box), so that gtos-trainer can write racer bundles without linking the planner.
add_library(gtos_space STATIC
  population_file.cc
  racer_bundle.cc
  space.cc
)
target_link_libraries(gtos_space PUBLIC gtos_opt gtos_game gtos_nn gtos_io gtos_core PRIVATE gtos_options)
# gtos_objective: the segment simulator behind the game trees, genome evaluation (the basis
# functions over a scenario set), the online game-theoretic racer, and the constant model of a
# race on one track. No transport, no stage logic.
add_library(gtos_objective STATIC
  evaluation.cc
  online_racer.cc
  race_world.cc
  segment_simulator.cc
)
target_link_libraries(gtos_objective PUBLIC gtos_space gtos_planner gtos_opt gtos_game gtos_nn gtos_core PRIVATE gtos_io gtos_options)
