//! The one error shape of config validation: field, value, allowed values.

use rsa_core::ModelError;

/// `config <field> = <value>: <allowed>` (rsa-core's `ModelError` has no config variant yet, so
/// this travels as a backend error with the same wording as `rsa_core::Error::Config`).
pub(crate) fn config_error(field: &str, value: impl std::fmt::Display, allowed: &str) -> ModelError {
    ModelError::Backend(format!("config `{field}` = {value}: {allowed}"))
}
