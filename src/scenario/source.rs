//! The scenario file being read ([`Source`]): its name, its text and where its sounds come
//! from, for the loader ([`super::load`]) and the layers ([`super::layers`]) to locate errors.

use super::error::{Origin, ScenarioError};
use crate::audio::SoundFiles;

/// The scenario file being read, for errors.
pub(super) struct Source<'a> {
    /// The file's name as given.
    pub(super) file: &'a str,
    /// Its text.
    pub(super) text: &'a str,
    /// Where its sound files come from.
    pub(super) sounds: &'a SoundFiles,
}

impl Source<'_> {
    pub(super) fn origin(&self, line_col: Option<(usize, usize)>) -> Origin {
        Origin {
            file: self.file.to_string(),
            line_col,
            case: None,
            set_arg: None,
        }
    }
    pub(super) fn error(
        &self,
        at: Option<(usize, usize)>,
        key: &str,
        message: String,
    ) -> ScenarioError {
        ScenarioError::Parse {
            origin: Box::new(self.origin(at)),
            key: Some(key.to_string()),
            message,
        }
    }
}
