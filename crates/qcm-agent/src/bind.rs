//! Binding a model to a world by name: which world observation feeds each observed variable of
//! the model, and which world action each action variable of the model sets.

use qcm_model::{Model, VarId};
use qcm_world::World;

/// A model bound to a world, built only by [`Binding::new`], which checks every name.
#[derive(Debug, Clone, PartialEq)]
pub struct Binding {
    pub(crate) observed: Vec<(VarId, usize)>,
    pub(crate) actions: Vec<Option<VarId>>,
}

/// A model and a world that do not fit together.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum BindError {
    /// An observed variable of the model that the world does not observe.
    #[error("the model observes `{name}`, which the world does not report (it reports {observed})")]
    Unobserved {
        /// The variable.
        name: String,
        /// What the world reports, comma separated.
        observed: String,
    },
    /// An action variable of the model that the world does not take.
    #[error("the model sets action `{name}`, which the world does not take (it takes {actions})")]
    UnknownAction {
        /// The variable.
        name: String,
        /// The world's actions, comma separated.
        actions: String,
    },
}

impl Binding {
    /// For each observed variable of the model: its index in [`World::sense`].
    pub fn observed(&self) -> &[(VarId, usize)] {
        &self.observed
    }

    /// For each action of the world, in its order: the model's action variable that sets it, if
    /// the model has one by that name (a world action the model does not name stays idle).
    pub fn actions(&self) -> &[Option<VarId>] {
        &self.actions
    }

    /// Binds every observed variable and every action variable of `model` to `world` by name.
    pub fn new(model: &Model, world: &impl World) -> Result<Binding, BindError> {
        let names = world.observed();
        let mut observed = Vec::new();
        for id in model.observed() {
            let name = model.name(id);
            let index =
                names
                    .iter()
                    .position(|n| n == name)
                    .ok_or_else(|| BindError::Unobserved {
                        name: name.to_owned(),
                        observed: names.join(", "),
                    })?;
            observed.push((id, index));
        }
        let world_actions = world.actions();
        for id in model.actions() {
            if !world_actions.iter().any(|a| a.name == model.name(id)) {
                return Err(BindError::UnknownAction {
                    name: model.name(id).to_owned(),
                    actions: world_actions
                        .iter()
                        .map(|a| a.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
        }
        let actions = world_actions
            .iter()
            .map(|a| {
                model
                    .id(&a.name)
                    .filter(|id| model.actions().any(|m| m == *id))
            })
            .collect();
        Ok(Binding { observed, actions })
    }
}
