//! The library's workspaces as the subcommands use them: a [`Data`], and a [`Derivatives`] and
//! a [`Centroidal`] made on first use; and [`map`], items evaluated in input order on a worker pool with one
//! workspace per worker task (none depends on what an earlier item left in it, so the bytes
//! written never depend on the scheduling).

use armdyn::{Centroidal, Data, Derivatives, Model};
use rayon::prelude::*;

/// Fewest items a worker task takes at once, so that its workspace serves many.
const MIN_ITEMS_PER_TASK: usize = 16;

/// A [`Data`] and, once asked for, a [`Derivatives`] for one model.
pub struct Workspace {
    /// The algorithms' workspace.
    pub data: Data,
    derivatives: Option<Derivatives>,
    centroidal: Option<Centroidal>,
}

impl Workspace {
    /// The workspace of `model` (the derivatives' follows on first use).
    pub fn new(model: &Model) -> Self {
        Self { data: Data::new(model), derivatives: None, centroidal: None }
    }

    /// The `Data` and the `Centroidal` workspace (made now if this is the first use).
    pub fn with_centroidal(&mut self, model: &Model) -> (&mut Data, &mut Centroidal) {
        let centroidal = self.centroidal.get_or_insert_with(|| Centroidal::new(model));
        (&mut self.data, centroidal)
    }

    /// The `Data` and the `Derivatives` (made now if this is the first use).
    pub fn with_derivatives(&mut self, model: &Model) -> (&mut Data, &mut Derivatives) {
        let derivatives = self.derivatives.get_or_insert_with(|| Derivatives::new(model));
        (&mut self.data, derivatives)
    }
}

/// `f(workspace, item)` for every item, results in input order: on `pool` (one workspace per
/// worker task), or on the calling thread with one workspace.
pub fn map<T, R, F>(model: &Model, items: &[T], pool: Option<&rayon::ThreadPool>, f: F) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(&mut Workspace, &T) -> R + Sync + Send,
{
    match pool {
        Some(pool) => pool.install(|| {
            items
                .par_iter()
                .with_min_len(MIN_ITEMS_PER_TASK)
                .map_init(|| Workspace::new(model), |ws, item| f(ws, item))
                .collect()
        }),
        None => {
            let mut ws = Workspace::new(model);
            items.iter().map(|item| f(&mut ws, item)).collect()
        }
    }
}
