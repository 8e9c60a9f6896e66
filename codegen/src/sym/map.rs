//! [`SymbolMap`]: how the symbols of one arena stand for the symbols of another, for a model
//! derived in an arena of its own whose expressions are read with another arena's inputs.

use std::collections::BTreeMap;

use super::{Arena, SymId, SymbolKind};

/// Symbols of one arena (the *from* arena) as symbols of another (the *to* arena), made where
/// the two models are derived and carried with them, so that no later stage matches them again.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SymbolMap {
    map: BTreeMap<SymId, SymId>,
}

impl SymbolMap {
    /// No symbol mapped.
    pub fn new() -> SymbolMap {
        SymbolMap::default()
    }

    /// The parameters of `from` as the parameters of `to` that the same robot gave the same
    /// name: two derivations of one robot name each of its numbers alike. A parameter of `from`
    /// that `to` lacks is left out (reading it is an unbound symbol).
    pub fn parameters(from: &Arena, to: &Arena) -> SymbolMap {
        let mut map = SymbolMap::new();
        for (i, s) in from.symbols().iter().enumerate() {
            if s.kind != SymbolKind::Parameter {
                continue;
            }
            if let Some(t) = to.find_symbol(&s.name)
                && to.symbol(t).kind == SymbolKind::Parameter
            {
                map.insert(SymId(i as u32), t);
            }
        }
        map
    }

    /// Map `from` to `to`.
    pub fn insert(&mut self, from: SymId, to: SymId) {
        self.map.insert(from, to);
    }

    /// The symbol `from` stands for.
    pub fn get(&self, from: SymId) -> Option<SymId> {
        self.map.get(&from).copied()
    }

    /// The pairs, by `from`.
    pub fn iter(&self) -> impl Iterator<Item = (SymId, SymId)> + '_ {
        self.map.iter().map(|(f, t)| (*f, *t))
    }

    /// Number of symbols mapped.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_map_to_the_parameters_of_the_same_name() {
        let mut from = Arena::new();
        let mut to = Arena::new();
        to.var("q");
        to.param("m", 2.0);
        to.var("l");
        from.var("x");
        from.param("m", 2.0);
        from.param("l", 1.0);
        from.param("only_here", 1.0);
        let id = |a: &Arena, n: &str| a.find_symbol(n).expect("declared");
        let (m_from, l_from, only) = (id(&from, "m"), id(&from, "l"), id(&from, "only_here"));
        let m_to = id(&to, "m");
        let map = SymbolMap::parameters(&from, &to);
        assert_eq!(map.get(m_from), Some(m_to));
        assert_eq!(
            map.get(l_from),
            None,
            "a variable of the other arena is not a parameter"
        );
        assert_eq!(map.get(only), None);
        assert_eq!(map.len(), 1);
    }
}
