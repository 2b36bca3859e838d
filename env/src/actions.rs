//! The rules an environment step's actions and an episode's boxes must follow, shared by the
//! trainer's environment (`FarmEnv::step`) and the Python package (`wakesteer`), so that both
//! refuse the same inputs with the same words.
//!
//! - One action per agent, no more and no fewer ([`ActionError::WrongCount`]).
//! - Every action finite ([`ActionError::NonFinite`]): NaN or inf is a bug in the policy, and
//!   reading it as yaw 0 (what [`crate::env::setpoint_for`] does for the runtime's sake) would
//!   hide it from the learner.
//! - Finite values outside [-1, 1] are clamped, as the action space documents
//!   ([`clamp_action`]); that is what the turbine's runtime does with its actor's output.
//! - An episode's box is one of the config's pool ([`EpisodeError::BoxOutOfPool`]), and an
//!   episode is not stepped before its start or after its truncation
//!   ([`EpisodeError::NotStarted`], [`EpisodeError::Ended`]).

/// Why a step's actions were refused.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ActionError {
    /// Not one action per agent.
    WrongCount {
        /// Actions given.
        got: usize,
        /// Agents (turbines).
        expected: usize,
    },
    /// An action is NaN or infinite.
    NonFinite {
        /// The agent (turbine index).
        agent: usize,
        /// The value.
        value: f32,
    },
}

impl std::fmt::Display for ActionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ActionError::WrongCount { got, expected } => write!(
                f,
                "{got} actions for {expected} agents: give exactly one action in [-1, 1] per agent"
            ),
            ActionError::NonFinite { agent, value } => write!(
                f,
                "the action of agent {agent} (wt{agent}) is {value}: actions must be finite \
                 (values outside [-1, 1] are clamped)"
            ),
        }
    }
}

impl std::error::Error for ActionError {}

/// Check a step's actions: exactly `n_agents` values, all finite. Out-of-range finite values
/// pass (they are clamped to [-1, 1], [`clamp_action`]).
pub fn check_actions(actions: &[f32], n_agents: usize) -> Result<(), ActionError> {
    if actions.len() != n_agents {
        return Err(ActionError::WrongCount {
            got: actions.len(),
            expected: n_agents,
        });
    }
    match actions.iter().position(|a| !a.is_finite()) {
        Some(agent) => Err(ActionError::NonFinite {
            agent,
            value: actions[agent],
        }),
        None => Ok(()),
    }
}

/// A finite action clamped to the action space [-1, 1].
pub fn clamp_action(a: f32) -> f32 {
    a.clamp(-1.0, 1.0)
}

/// Why an episode could not be started or stepped.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum EpisodeError {
    /// A box index outside the config's pool.
    BoxOutOfPool {
        /// The index asked for.
        index: usize,
        /// Boxes in the pool (`env.box_pool`).
        pool_len: usize,
    },
    /// A step before the first reset.
    NotStarted,
    /// A step after the episode was truncated at the reset interval.
    Ended {
        /// Steps taken in the episode.
        steps: usize,
        /// The config's `env.reset_interval`.
        reset_interval: usize,
    },
}

impl std::fmt::Display for EpisodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EpisodeError::BoxOutOfPool { index, pool_len } => write!(
                f,
                "box {index} is not in the pool of {pool_len} boxes (env.box_pool): expected 0..={}",
                pool_len.saturating_sub(1)
            ),
            EpisodeError::NotStarted => write!(f, "step before reset: call reset() first"),
            EpisodeError::Ended {
                steps,
                reset_interval,
            } => write!(
                f,
                "step after the episode ended (truncated after {steps} steps, env.reset_interval = \
                 {reset_interval}): call reset() to start the next one"
            ),
        }
    }
}

impl std::error::Error for EpisodeError {}

/// Check a box index against the pool.
pub fn check_box(index: usize, pool_len: usize) -> Result<(), EpisodeError> {
    if index < pool_len {
        Ok(())
    } else {
        Err(EpisodeError::BoxOutOfPool { index, pool_len })
    }
}

/// Check that an episode may take another step: `steps` taken since its reset (`None`: not
/// started), truncated once `steps` reaches `reset_interval`.
pub fn check_step(steps: Option<usize>, reset_interval: usize) -> Result<(), EpisodeError> {
    match steps {
        None => Err(EpisodeError::NotStarted),
        Some(steps) if steps >= reset_interval => Err(EpisodeError::Ended {
            steps,
            reset_interval,
        }),
        Some(_) => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_finite_action_per_agent_passes_and_out_of_range_is_clamped() {
        assert_eq!(check_actions(&[0.0, -1.0, 1.0], 3), Ok(()));
        assert_eq!(check_actions(&[5.0, -7.5, 1e30], 3), Ok(()));
        assert_eq!(clamp_action(5.0), 1.0);
        assert_eq!(clamp_action(-7.5), -1.0);
        assert_eq!(clamp_action(0.25), 0.25);
    }

    #[test]
    fn wrong_counts_and_non_finite_actions_are_refused_by_name() {
        assert_eq!(
            check_actions(&[0.0, 0.0, 0.0, 0.0], 3),
            Err(ActionError::WrongCount {
                got: 4,
                expected: 3
            })
        );
        assert_eq!(
            check_actions(&[], 3),
            Err(ActionError::WrongCount {
                got: 0,
                expected: 3
            })
        );
        let e = check_actions(&[0.0, f32::NAN, 0.0], 3).unwrap_err();
        assert!(matches!(e, ActionError::NonFinite { agent: 1, value } if value.is_nan()));
        assert!(e.to_string().contains("wt1"), "{e}");
        assert_eq!(
            check_actions(&[0.0, 0.0, f32::NEG_INFINITY], 3),
            Err(ActionError::NonFinite {
                agent: 2,
                value: f32::NEG_INFINITY
            })
        );
        assert!(check_actions(&[0.0; 2], 3)
            .unwrap_err()
            .to_string()
            .contains("2 actions for 3 agents"));
    }

    #[test]
    fn boxes_outside_the_pool_and_steps_outside_an_episode_are_refused() {
        assert_eq!(check_box(3, 4), Ok(()));
        assert_eq!(
            check_box(99, 4),
            Err(EpisodeError::BoxOutOfPool {
                index: 99,
                pool_len: 4
            })
        );
        assert!(check_box(4, 4).unwrap_err().to_string().contains("0..=3"));
        assert_eq!(check_step(None, 6), Err(EpisodeError::NotStarted));
        assert_eq!(check_step(Some(0), 6), Ok(()));
        assert_eq!(check_step(Some(5), 6), Ok(()));
        assert_eq!(
            check_step(Some(6), 6),
            Err(EpisodeError::Ended {
                steps: 6,
                reset_interval: 6
            })
        );
    }
}
