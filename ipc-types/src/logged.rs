//! How the samples with fixed arrays or text are logged as JSON: arrays as their valid entries
//! only (and read back into fixed arrays), an event's text as a string.

use crate::samples::{
    Header, Obstacle, ObstacleTracks, ObstacleTruth, SupervisorEvent, Track, EVENT_TEXT_LEN,
};
use crate::MAX_OBSTACLES;
use serde::{Deserialize, Serialize};

/// Serialises the valid entries only, so a log holds what the sample means, not the padding.
impl Serialize for ObstacleTruth {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("ObstacleTruth", 3)?;
        s.serialize_field("header", &self.header)?;
        s.serialize_field("count", &self.count)?;
        s.serialize_field("obstacles", self.active())?;
        s.end()
    }
}

/// Serialises the valid entries only.
impl Serialize for ObstacleTracks {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("ObstacleTracks", 3)?;
        s.serialize_field("header", &self.header)?;
        s.serialize_field("count", &self.count)?;
        s.serialize_field("tracks", self.active())?;
        s.end()
    }
}

/// Serialises the text as a string.
impl Serialize for SupervisorEvent {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("SupervisorEvent", 5)?;
        s.serialize_field("header", &self.header)?;
        s.serialize_field("kind", &self.kind)?;
        s.serialize_field("process", &self.process)?;
        s.serialize_field("value", &self.value)?;
        s.serialize_field("text", &self.text())?;
        s.end()
    }
}

/// Reads what [`Serialize`] wrote for [`ObstacleTruth`]: the valid entries only.
impl<'de> Deserialize<'de> for ObstacleTruth {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Logged {
            header: Header,
            count: u32,
            obstacles: Vec<Obstacle>,
        }
        let logged = Logged::deserialize(deserializer)?;
        let mut truth = ObstacleTruth {
            header: logged.header,
            count: logged.count,
            ..ObstacleTruth::default()
        };
        fill_front(&mut truth.obstacles, &logged.obstacles, logged.count)?;
        Ok(truth)
    }
}

/// Reads what [`Serialize`] wrote for [`ObstacleTracks`]: the valid entries only.
impl<'de> Deserialize<'de> for ObstacleTracks {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Logged {
            header: Header,
            count: u32,
            tracks: Vec<Track>,
        }
        let logged = Logged::deserialize(deserializer)?;
        let mut tracks = ObstacleTracks {
            header: logged.header,
            count: logged.count,
            ..ObstacleTracks::default()
        };
        fill_front(&mut tracks.tracks, &logged.tracks, logged.count)?;
        Ok(tracks)
    }
}

/// Copies the logged entries to the front of a fixed array; refuses more than it holds or a
/// count that disagrees with the entries.
fn fill_front<T: Copy, E: serde::de::Error>(
    array: &mut [T; MAX_OBSTACLES],
    entries: &[T],
    count: u32,
) -> Result<(), E> {
    if entries.len() > MAX_OBSTACLES {
        return Err(E::invalid_length(
            entries.len(),
            &"at most MAX_OBSTACLES entries",
        ));
    }
    if entries.len() != count.min(MAX_OBSTACLES as u32) as usize {
        return Err(E::custom(format!(
            "count {count} but {} entries",
            entries.len()
        )));
    }
    array[..entries.len()].copy_from_slice(entries);
    Ok(())
}

/// Reads what [`Serialize`] wrote for [`SupervisorEvent`]: the text as a string.
impl<'de> Deserialize<'de> for SupervisorEvent {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Logged {
            header: Header,
            kind: u32,
            process: u32,
            value: f64,
            text: String,
        }
        let logged = Logged::deserialize(deserializer)?;
        if logged.text.len() > EVENT_TEXT_LEN {
            return Err(serde::de::Error::invalid_length(
                logged.text.len(),
                &"at most EVENT_TEXT_LEN bytes",
            ));
        }
        let mut event = SupervisorEvent {
            header: logged.header,
            kind: logged.kind,
            process: logged.process,
            value: logged.value,
            ..SupervisorEvent::default()
        };
        event.text[..logged.text.len()].copy_from_slice(logged.text.as_bytes());
        Ok(event)
    }
}
