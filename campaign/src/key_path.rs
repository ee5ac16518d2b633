//! A scenario key as a campaign names it (`t_b_s`, `initial.ee_pos_error_m[1]`,
//! `channels.base_to_plant.delay_s`): a path into the scenario as a TOML value.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// A parsed key.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct KeyPath(pub(crate) Vec<Seg>);

impl KeyPath {
    /// `a.b[2].c`; `None` when it is not of that form.
    pub(crate) fn parse(key: &str) -> Option<KeyPath> {
        let mut segs = Vec::new();
        for part in key.split('.') {
            let (name, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return None;
            }
            segs.push(Seg::Key(name.to_string()));
            while !rest.is_empty() {
                let close = rest.find(']')?;
                if !rest.starts_with('[') {
                    return None;
                }
                segs.push(Seg::Index(rest[1..close].parse().ok()?));
                rest = &rest[close + 1..];
            }
        }
        Some(KeyPath(segs))
    }

    pub(crate) fn get<'a>(&self, v: &'a toml::Value) -> Option<&'a toml::Value> {
        let mut v = v;
        for s in &self.0 {
            v = match s {
                Seg::Key(k) => v.as_table()?.get(k)?,
                Seg::Index(i) => v.as_array()?.get(*i)?,
            };
        }
        Some(v)
    }

    pub(crate) fn get_mut<'a>(&self, v: &'a mut toml::Value) -> Option<&'a mut toml::Value> {
        let mut v = v;
        for s in &self.0 {
            v = match s {
                Seg::Key(k) => v.as_table_mut()?.get_mut(k)?,
                Seg::Index(i) => v.as_array_mut()?.get_mut(*i)?,
            };
        }
        Some(v)
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if i == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// A number of the scenario: a float, or an integer (kept an integer when set).
pub(crate) fn number(v: &toml::Value) -> Option<(f64, bool)> {
    match v {
        toml::Value::Float(x) => Some((*x, false)),
        toml::Value::Integer(n) => Some((*n as f64, true)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_parse_and_print_back() {
        for k in [
            "t_b_s",
            "initial.ee_pos_error_m[1]",
            "model.link[0].inertia_kgm2[2]",
        ] {
            assert_eq!(KeyPath::parse(k).unwrap().to_string(), k);
        }
        for k in ["", "a..b", "a[x]", "a[1", "a b", "a]1["] {
            assert!(KeyPath::parse(k).is_none(), "{k}");
        }
    }

    #[test]
    fn get_and_set_reach_nested_values() {
        let mut v: toml::Value = toml::from_str("a = 1\n[b]\nc = [1.0, 2.5]\n").unwrap();
        let p = KeyPath::parse("b.c[1]").unwrap();
        assert_eq!(p.get(&v).and_then(number), Some((2.5, false)));
        *p.get_mut(&mut v).unwrap() = toml::Value::Float(3.0);
        assert_eq!(p.get(&v).and_then(number), Some((3.0, false)));
        assert_eq!(
            KeyPath::parse("a").unwrap().get(&v).and_then(number),
            Some((1.0, true))
        );
        assert!(KeyPath::parse("b.d").unwrap().get(&v).is_none());
    }
}
