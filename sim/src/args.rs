//! Parsing of numeric command-line values, with errors that name the flag.

use crate::CliError;

/// A comma-separated list of finite numbers, e.g. `0.1,-0.2,3e-1`.
pub fn parse_vector(flag: &str, text: &str) -> Result<Vec<f64>, CliError> {
    if text.trim().is_empty() {
        return Err(CliError::msg(format!(
            "{flag}: expected comma-separated numbers, got nothing"
        )));
    }
    text.split(',')
        .enumerate()
        .map(|(i, t)| {
            let t = t.trim();
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(CliError::msg(format!(
                    "{flag}: entry {} ('{t}') is not finite",
                    i + 1
                ))),
                Err(_) => Err(CliError::msg(format!(
                    "{flag}: entry {} ('{t}') is not a number",
                    i + 1
                ))),
            }
        })
        .collect()
}

/// A vector that must have `n` entries, one per joint.
pub fn parse_joint_vector(flag: &str, text: &str, joints: &[String]) -> Result<Vec<f64>, CliError> {
    let v = parse_vector(flag, text)?;
    if v.len() != joints.len() {
        return Err(CliError::msg(format!(
            "{flag}: expected {} values (joints {}), got {}",
            joints.len(),
            joints.join(", "),
            v.len()
        )));
    }
    Ok(v)
}

/// A gravity vector of three finite numbers.
pub fn parse_gravity(text: &str) -> Result<[f64; 3], CliError> {
    let v = parse_vector("--gravity", text)?;
    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
        CliError::msg(format!(
            "--gravity: expected 3 values x,y,z, got {}",
            v.len()
        ))
    })
}

/// A `name=value` setting of a parameter.
pub fn parse_set(text: &str) -> Result<(String, f64), CliError> {
    let Some((name, value)) = text.split_once('=') else {
        return Err(CliError::msg(format!(
            "--set: expected name=value, got '{text}'"
        )));
    };
    let v = parse_vector(&format!("--set {name}"), value)?;
    match v.as_slice() {
        [x] => Ok((name.trim().to_string(), *x)),
        _ => Err(CliError::msg(format!(
            "--set {name}: expected one number, got '{value}'"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_refuses() {
        assert_eq!(
            parse_vector("--q", "0.1, -2,3e-1").unwrap(),
            vec![0.1, -2.0, 0.3]
        );
        assert!(
            parse_vector("--q", "0.1,x")
                .unwrap_err()
                .to_string()
                .contains("entry 2 ('x')")
        );
        assert!(
            parse_vector("--q", "nan")
                .unwrap_err()
                .to_string()
                .contains("not finite")
        );
        assert!(parse_vector("--q", "").is_err());
        let j = vec!["a".to_string(), "b".to_string()];
        assert!(
            parse_joint_vector("--q", "1", &j)
                .unwrap_err()
                .to_string()
                .contains("expected 2 values")
        );
        assert_eq!(parse_gravity("0,0,-9.81").unwrap(), [0.0, 0.0, -9.81]);
        assert!(parse_gravity("0,1").is_err());
        assert_eq!(parse_set("beta=0.1").unwrap(), ("beta".to_string(), 0.1));
        assert!(parse_set("beta").is_err());
        assert!(parse_set("beta=x").is_err());
    }
}
