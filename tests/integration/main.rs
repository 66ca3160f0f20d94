//! Integration tests, linked as one binary.

/// Shared helpers: shipped files, random tracks, the binary, temp folders.
mod common;
/// The course-map fixture generator (shared with the examples): maps of known geometry.
#[path = "../common/course_map.rs"]
mod map_fixture;

/// The accumulator (issue 18): the pack's closed forms, regeneration, the accumulator-side
/// cap, energy conservation over a stint, running out, sagging, absent, bad keys.
mod accumulator;
/// The axle model's closed forms: cornering with load transfer, RWD launch, fixed-bias
/// braking, a gear shift's lost time (MODEL.md §8).
mod axle_closed_forms;
/// The independent axle-model envelope agrees with the solver node by node.
mod axle_envelope;
/// The axle model written out again for the tests (MODEL.md §8).
mod axle_physics;
/// Property tests of the axle model: more grip, power, less mass, lower CoG, AWD.
mod axle_properties;
/// Neutral axle keys give the single mass's lap.
mod axle_reduction;
/// The table of bad inputs: exit 2, one line naming the file, nothing written.
mod bad_inputs;
/// The shipped cars and the `.tir` reader: every car loads, its keys resolve.
mod car_files;
/// Logs without positions (time, speed, yaw rate or lateral acceleration): generated from
/// known tracks, read as their curvature profile.
mod channel_log;
/// `lapsim check`: regression cases, JUnit, --update.
mod check;
/// The command line: outputs, formats, errors and exit codes.
mod cli;
/// `lapsim compare`: correlation, alignment, fitting against known logs.
mod compare;
/// Tolerance and element length move the lap time as little as they should.
mod convergence;
/// The shipped course map and its sidecar are current and readable.
mod course_map;
/// An independent global forward/backward envelope agrees with the segment solver.
mod envelope;
/// The electric car's outputs: velocity.csv's pack columns, the run summary, the endurance
/// report and `endurance_energy.png`.
mod ev_outputs;
/// `lapsim events`: scoring against published results, event times, budgets, the CLI.
mod events;
/// Inputs the fuzzers found (crashes, hangs, memory), now clear errors.
mod fuzz_regressions;
/// GPS logs of known geometry through the default import: lap time, length, error bar.
mod geometry;
/// The track seam: formats by extension and header, sidecars, flags that do not apply.
mod import;
/// The binary from an empty folder: the built-in cars, tracks, rules and field.
mod install;
/// Physical invariants of every profile: continuity, grip, caps, shapes.
mod invariants;
/// Killed runs and sweeps: every file old or new, finished rows kept, --resume completes.
mod kill;
/// The operating columns of velocity.csv, `lapsim ggv`, the g-g plots, fuel and CO2.
mod outputs;
/// Closed-form cases: straight-line acceleration, apex speed and braking without aero.
mod physics;
/// Plots decode, have their size and are not blank.
mod plots;
/// Property tests: solver invariants and monotonicities on random cars and tracks.
mod properties;
/// Course-map images → centre line → track: rendered geometry and real maps.
mod raster;
/// The README's example commands print what it shows.
mod readme;
/// The road under the car (issue 17) where its terms combine: a banked dip, a descent.
mod road_combined;
/// The road's outputs (issue 17): velocity.csv's road columns, sectors, elevation.png.
mod road_outputs;
/// The road under the car (issue 17): grade, banking, crests, grip patches by hand.
mod road_physics;
/// The road from every source (issue 17): heights, GPS altitude, banks, grip, sectors.
mod road_sources;
/// Where the segments are cut does not change the lap (thesis fig. 2-8).
mod segmentation;
/// CSV track sources: GPS logs, x/y lines, curvature profiles, segment tables, cone maps.
mod sources;
/// Energy strategies: lift-and-coast's closed form, the strategies on one budget.
mod strategy;
/// Overrides, sweeps and sensitivities.
mod sweep;
/// The thesis' numbers with the shipped car (MODEL.md §6).
mod thesis;
