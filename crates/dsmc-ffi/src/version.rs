//! The library's version, in the header as `DSMC_VERSION_MAJOR`, `_MINOR` and `_PATCH`: the
//! workspace's version (Cargo.toml), which the Python package and the crates carry too.
//!
//! cbindgen copies only literal constants into the header, so the numbers are written out here,
//! and the build fails (the `const` assertion below) when Cargo.toml's version says otherwise.

/// The major version: a C program built for another major version may not compile or behave alike.
pub const DSMC_VERSION_MAJOR: u32 = 0;
/// The minor version (before 1.0, a change that breaks existing code bumps it).
pub const DSMC_VERSION_MINOR: u32 = 2;
/// The patch version.
pub const DSMC_VERSION_PATCH: u32 = 0;

const _: () = {
    assert!(
        DSMC_VERSION_MAJOR == decimal(env!("CARGO_PKG_VERSION_MAJOR"))
            && DSMC_VERSION_MINOR == decimal(env!("CARGO_PKG_VERSION_MINOR"))
            && DSMC_VERSION_PATCH == decimal(env!("CARGO_PKG_VERSION_PATCH")),
        "DSMC_VERSION_* in src/version.rs differ from Cargo.toml's version: update them and regenerate the header"
    );
};

/// The value of a string of decimal digits (Cargo's version parts are such strings).
/// Cost: one multiply-add per digit, at compile time.
const fn decimal(digits: &str) -> u32 {
    let mut rest = digits.as_bytes();
    let mut value = 0;
    while let [digit, tail @ ..] = rest {
        value = value * 10 + (*digit - b'0') as u32;
        rest = tail;
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_version_is_cargos() {
        let cargo = [
            env!("CARGO_PKG_VERSION_MAJOR"),
            env!("CARGO_PKG_VERSION_MINOR"),
            env!("CARGO_PKG_VERSION_PATCH"),
        ];
        let cargo = cargo.map(|part| part.parse::<u32>().unwrap());
        assert_eq!([DSMC_VERSION_MAJOR, DSMC_VERSION_MINOR, DSMC_VERSION_PATCH], cargo);
        assert_eq!(decimal("0"), 0);
        assert_eq!(decimal("4096"), 4096);
    }
}
