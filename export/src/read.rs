//! A parsed blob back into plain arrays ([`PolicySpec`]), and the per-turbine blob a single
//! turbine controller needs: only its own actor, with the farm's header (which records the
//! farm size; the actor record keeps the turbine index), and the same policy with another
//! yaw dead band (a commissioning setting: the actors are unchanged).

use crate::{build_blob, ActorSpec, ExportError, LayerSpec, PolicySpec};
use wakesteer_runtime::Policy;

/// The policy as plain arrays (weights row-major, as [`build_blob`] takes them; every index
/// is inside the validated shapes, so no weight is missing): building
/// it again gives the same bytes.
pub fn spec_of(policy: &Policy<'_>) -> PolicySpec {
    PolicySpec {
        header: *policy.header(),
        actors: policy
            .actors()
            .iter()
            .map(|a| ActorSpec {
                turbine: a.turbine,
                layers: a
                    .layers
                    .iter()
                    .map(|l| LayerSpec {
                        inputs: l.inputs,
                        outputs: l.outputs,
                        activation: l.activation,
                        weights: (0..l.outputs)
                            .flat_map(|o| (0..l.inputs).map(move |i| l.weight(o, i).unwrap_or(0.0)))
                            .collect(),
                        bias: l.bias.to_vec(),
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// A blob with only `turbine`'s actor (the header unchanged: it still says how many
/// turbines the farm has). An error if the policy has no actor for that turbine.
pub fn single_turbine_blob(policy: &Policy<'_>, turbine: u8) -> Result<Vec<u8>, ExportError> {
    let mut spec = spec_of(policy);
    spec.actors.retain(|a| a.turbine == turbine);
    if spec.actors.is_empty() {
        return Err(ExportError::Shape(format!(
            "the policy has no actor for turbine {turbine} (turbines {:?})",
            policy
                .actors()
                .iter()
                .map(|a| a.turbine)
                .collect::<Vec<_>>()
        )));
    }
    build_blob(&spec)
}

/// The same policy with the runtime's yaw dead band set to `deg` (header field
/// `yaw_deadband_deg`, format v2): the actors and every other header field stay as they are,
/// so an operator can widen the band at commissioning without retraining. The header checks
/// of [`build_blob`] apply (finite, >= 0, below the widest target change).
pub fn with_yaw_deadband(policy: &Policy<'_>, deg: f32) -> Result<Vec<u8>, ExportError> {
    let mut spec = spec_of(policy);
    spec.header.yaw_deadband_deg = deg;
    build_blob(&spec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{synthetic, AlignedBytes};
    use wakesteer_runtime::{Controller, ScadaSample};

    #[test]
    fn a_blob_reads_back_to_the_same_bytes_and_splits_per_turbine() {
        let full = build_blob(&synthetic::synthetic_policy(3, 3, &[13, 7])).unwrap();
        let a = AlignedBytes::new(&full);
        let p = Policy::from_bytes(a.as_bytes()).unwrap();
        assert_eq!(
            build_blob(&spec_of(&p)).unwrap(),
            full,
            "round trip changed bytes"
        );
        let one = single_turbine_blob(&p, 1).unwrap();
        let b = AlignedBytes::new(&one);
        let q = Policy::from_bytes(b.as_bytes()).unwrap();
        assert_eq!(q.actors().len(), 1);
        assert_eq!(q.header().n_turbines, 3);
        assert!(
            Controller::new(&q, 0).is_err(),
            "turbine 0 is not in the split blob"
        );
        // The split blob commands exactly what the full one does for turbine 1.
        let (mut cf, mut cs) = (
            Controller::new(&p, 1).unwrap(),
            Controller::new(&q, 1).unwrap(),
        );
        for k in 0..200 {
            let s = ScadaSample {
                wind_speed_ms: 8.0 + (k % 7) as f32 * 0.3,
                wind_direction_deg: 265.0 + (k % 11) as f32,
                yaw_offset_deg: cf.command_deg(),
            };
            assert_eq!(cf.step(&s), cs.step(&s), "step {k}");
        }
        assert!(single_turbine_blob(&p, 7).is_err());
        assert!(one.len() < full.len() / 2);
    }

    #[test]
    fn a_wider_dead_band_keeps_the_actors_and_moves_the_yaw_less() {
        let full = build_blob(&synthetic::synthetic_policy(3, 3, &[13, 7])).unwrap();
        let a = AlignedBytes::new(&full);
        let p = Policy::from_bytes(a.as_bytes()).unwrap();
        assert_eq!(p.header().yaw_deadband_deg, 0.0);
        assert_eq!(
            with_yaw_deadband(&p, 0.0).unwrap(),
            full,
            "band 0 is the same blob"
        );
        let wide = with_yaw_deadband(&p, 2.0).unwrap();
        let b = AlignedBytes::new(&wide);
        let q = Policy::from_bytes(b.as_bytes()).unwrap();
        assert_eq!(q.header().yaw_deadband_deg, 2.0);
        assert_eq!(spec_of(&q).actors, spec_of(&p).actors);
        // The same gusty trace: the banded command moves less often than the bare one.
        let moves = |policy: &Policy<'_>| {
            let mut c = Controller::new(policy, 0).unwrap();
            let mut last = c.command_deg();
            let mut n = 0;
            for k in 0..400 {
                let s = ScadaSample {
                    wind_speed_ms: 8.0 + ((k * 7) % 13) as f32 * 0.4,
                    wind_direction_deg: 262.0 + ((k * 5) % 17) as f32,
                    yaw_offset_deg: c.command_deg(),
                };
                let cmd = c.step(&s).yaw_offset_deg;
                if cmd != last {
                    n += 1;
                }
                last = cmd;
            }
            n
        };
        assert!(moves(&q) < moves(&p), "{} >= {}", moves(&q), moves(&p));
        for bad in [f32::NAN, -1.0, f32::INFINITY] {
            assert!(with_yaw_deadband(&p, bad).is_err(), "band {bad}");
        }
    }
}
