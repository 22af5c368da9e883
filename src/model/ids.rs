//! Typed indices into the model, and a vector indexed by fault, in the
//! spirit of naga's `Handle`/`HandleVec`: an index says what it points at, so
//! a fault's rank in construction order cannot be mistaken for its id.

use std::ops::{Index, IndexMut};

/// Index of a fault in [`Model::faults`](super::Model::faults) (sorted by name).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FaultId(pub u32);

impl FaultId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Index of a relation in [`Model::relations`](super::Model::relations)
/// (sorted by younger, then older).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RelationId(pub u32);

impl RelationId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One value per fault of a model, indexed by [`FaultId`].
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct PerFault<T> {
    values: Vec<T>,
}

impl<T> PerFault<T> {
    /// `values[i]` belongs to `FaultId(i)`.
    pub fn from_vec(values: Vec<T>) -> Self {
        PerFault { values }
    }

    /// `count` copies of `value`.
    pub fn filled(count: usize, value: T) -> Self
    where
        T: Clone,
    {
        PerFault {
            values: vec![value; count],
        }
    }

    pub fn len(&self) -> usize {
        self.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    pub fn get(&self, id: FaultId) -> Option<&T> {
        self.values.get(id.index())
    }

    /// Every value with its fault, in id order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (FaultId, &T)> + Clone {
        self.values
            .iter()
            .enumerate()
            .map(|(i, v)| (FaultId(i as u32), v))
    }

    /// The values in id order.
    pub fn values(&self) -> std::slice::Iter<'_, T> {
        self.values.iter()
    }
}

impl<T> Index<FaultId> for PerFault<T> {
    type Output = T;
    fn index(&self, id: FaultId) -> &T {
        &self.values[id.index()]
    }
}

impl<T> IndexMut<FaultId> for PerFault<T> {
    fn index_mut(&mut self, id: FaultId) -> &mut T {
        &mut self.values[id.index()]
    }
}

impl<T> FromIterator<T> for PerFault<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        PerFault {
            values: iter.into_iter().collect(),
        }
    }
}
