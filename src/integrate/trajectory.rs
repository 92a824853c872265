use crate::system::State;

/// Times and states of a solution.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory<const N: usize> {
    /// Times, increasing.
    pub t: Vec<f64>,
    /// States at those times.
    pub x: Vec<State<N>>,
}

impl<const N: usize> Trajectory<N> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Component `i` of every state.
    pub fn component(&self, i: usize) -> Vec<f64> {
        self.x.iter().map(|x| x[i]).collect()
    }
}
