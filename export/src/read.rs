//! A parsed blob back into plain arrays ([`PolicySpec`]), and the per-turbine blob a single
//! turbine controller needs: only its own actor, with the farm's header (which records the
//! farm size; the actor record keeps the turbine index).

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
}
