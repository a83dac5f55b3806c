# The simplest reward, M_t - M_{t-1} (-1 on collision); evaluation runs do not learn from it.
name: completeness
_target_: eeslam.env.reward_base.CompletenessGainReward
