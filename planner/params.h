// The planner's parameters; every field is written into the report.
#pragma once

namespace fibertwin {

struct PlannerParams {
  double dt_s = 0.05;            ///< planner step = trajectory sample interval
  double repulsion_gain = 0.6;   ///< lambda2 / lambda1 of eq. (7)
  double zone_margin_mm = 0.25;  ///< the zone ellipses contain the envelope grown by this
  /// No repulsion between a pair whose capsules, at their betas, stay this far apart whatever
  /// the alphas (< 0: repulsion as the zones say).
  double reach_margin_mm = 1.0;
  double avoid_min = 1.0;            ///< smallest avoidance zone D (weighted distance, §2.4)
  double avoid_max = 1.3;            ///< largest avoidance zone D
  double guard_clearance_mm = 0.02;  ///< the guard keeps every sampled and swept clearance above
  double stall_time_s = 2.0;  ///< stop when no positioner got closer to its goal for this long
  /// ... or when no more positioners have arrived than ever before for this long (0: never).
  double arrival_stall_s = 0;
  double max_time_s = 0;             ///< hard cap on the move; 0: max(2 x bound, bound + 10 s)
  double final_approach_s = 0.1;     ///< the repulsion fades out over the last this much of a move
  double escape_time_s = 1.0;        ///< no progress for this long: retract and go round
  bool escape_to_goal_alpha = true;  ///< retract while turning to the goal's alpha (else in place)
  int max_escapes = 1;               ///< retractions per positioner
  /// Progress is coming closer by this share of full speed since the last progress (a creep
  /// pushed along by a zone is not); 0: closer by 0.1 step in each step.
  double min_pace = 0;
  /// A stuck positioner escapes only after the time it needs alone (a detour is not a deadlock).
  bool patient = true;
  int max_yields = 0;  ///< times a positioner steps aside for a stuck neighbour (0 = never)
  int threads = 1;
  bool joint_parities = true;  ///< choose open parities jointly over neighbour pairs
  bool priorities = true;      ///< different zone sizes by priority (paper §2.4)
  /// The guard keeps every neighbour pair's swept volumes of a step apart, so the step is safe
  /// whatever the timing of the two moves within it (a dropped, late or slow command): the
  /// closed loop's guard. Off, it guards the synchronous linear motion the trajectory file
  /// commands.
  bool async_guard = false;
  /// How plan() builds the move (docs/method.md, "Deadlocks"): from the targets back to the
  /// start, played backwards, then forward for what is left; false: the DNF forward only.
  bool reverse = true;
  /// The attraction moves beta at full speed from the start and alpha once it needs as long as
  /// beta to finish (the way back folds first; reversed, the arm extends last).
  bool beta_first = false;
  /// Where the DNF's way back leaves someone short, it is also stepped as SDSS-V's planner steps
  /// it (planner/internal/greedy.h), and that way back kept if it leaves fewer short.
  bool reverse_greedy = true;
  /// Ways back planned; after each but the last, the positioners it left short go ahead (leg A).
  int reverse_rounds = 1;
  /// A descent back, or leg A, ends at this many lower bounds (or the bound plus the stall time).
  double reverse_time_factor = 2.0;
  int reverse_yields = 3;                ///< max_yields on the way back
  double reverse_arrival_stall_s = 5.0;  ///< arrival_stall_s on the way back
  /// Those the way back leaves short are first brought from their starts to where it left them
  /// (leg 0), if that succeeds within the time left.
  bool approach = true;
  /// Times one the way back leaves short further out gets the highest priority in the next round
  /// before it is left out.
  int promotions = 1;
  /// When the reverse strategy leaves someone short, plan forward too and keep the better plan.
  bool forward_fallback = true;
  /// ... and, where its target leaves the parity open, tried with the other parity.
  bool parity_retry = true;
  double overlap_step_s = 0.25;  ///< the delays tried when joining leg A and the way back
  /// Those every descent leaves short are brought home by searches in their own joint spaces,
  /// one neighbourhood at a time (planner/internal/finish.h).
  bool finish = true;
  /// ... within a move of at most this many lower bounds, or `max_time_s` where that is given.
  double finish_time_factor = 4.0;
  /// The move is shortened where the positioners that start late can start earlier, each by a
  /// shift of its own, and the few no shift fits find timed paths that arrive as soon
  /// (planner/internal/compact.h).
  bool compact = true;
  /// ... climbing its ladder up to this many times, each on the move the last climb shortened
  /// (1: the quickest plan; 100 MOONS fields 1.72 lower bounds at 1, 1.50 at 8, plan +60 %).
  int compact_passes = 8;
};

}  // namespace fibertwin
