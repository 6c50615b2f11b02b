//! The local names of a function body or block: `let`s and parameters.
//!
//! In: bindings made in evaluation order. Out: the innermost value bound
//! to a name. Looking up a name and binding one cost O(1) whatever the
//! number of names in scope, so a block of 100,000 `let`s checks in
//! linear time; leaving a block undoes its bindings in reverse.

use std::collections::HashMap;

use super::value::Value;

#[derive(Default)]
pub struct Scope<'a> {
    /// Every name's values, innermost last.
    values: HashMap<&'a str, Vec<Value>>,
    /// The names in the order they were bound, for [`Scope::truncate`].
    order: Vec<&'a str>,
}

impl<'a> Scope<'a> {
    pub fn bind(&mut self, name: &'a str, value: Value) {
        self.values.entry(name).or_default().push(value);
        self.order.push(name);
    }

    pub fn get(&self, name: &str) -> Option<&Value> {
        self.values.get(name).and_then(|values| values.last())
    }

    /// How many bindings there are: a mark to [`Scope::truncate`] back to.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Undoes the bindings made since `len() == mark`.
    pub fn truncate(&mut self, mark: usize) {
        while self.order.len() > mark {
            let name = self.order.pop().expect("longer than the mark");
            let values = self.values.get_mut(name).expect("a bound name");
            values.pop();
            if values.is_empty() {
                self.values.remove(name);
            }
        }
    }

    /// The names bound now, in no particular order (for suggestions).
    pub fn names(&self) -> impl Iterator<Item = &'a str> + '_ {
        self.values.keys().copied()
    }
}
