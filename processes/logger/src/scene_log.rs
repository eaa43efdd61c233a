//! The scene's channels in a log: [`SceneLog`] writes the frames a [`Scene`] completes into a
//! [`McapSink`], for the logger process and for anything else that logs a run the same way.

use crate::foxglove;
use crate::scene::{self, Scene, SceneFrame};
use crate::{ChannelId, LogError, McapSink};
use std::io::{Seek, Write};

/// A [`Scene`] and its three channels (`foxglove.SceneUpdate`, `foxglove.FrameTransform`,
/// `foxglove.PoseInFrame`) in one sink.
pub struct SceneLog {
    /// The scene: feed it the samples ([`crate::scene::SceneSample::feed`]).
    pub scene: Scene,
    update: ChannelId,
    transform: ChannelId,
    pose: ChannelId,
    sequence: u32,
}

impl SceneLog {
    /// Adds the scene's channels to `sink`.
    pub fn open<W: Write + Seek>(
        sink: &mut McapSink<W>,
        scene: Scene,
    ) -> Result<SceneLog, LogError> {
        Ok(SceneLog {
            scene,
            update: sink.add_json_topic(
                scene::SCENE_TOPIC,
                foxglove::SCENE_UPDATE_SCHEMA_NAME,
                &foxglove::scene_update_schema(),
            )?,
            transform: sink.add_json_topic(
                scene::TRANSFORM_TOPIC,
                foxglove::FRAME_TRANSFORM_SCHEMA_NAME,
                &foxglove::frame_transform_schema(),
            )?,
            pose: sink.add_json_topic(
                scene::POSE_TOPIC,
                foxglove::POSE_IN_FRAME_SCHEMA_NAME,
                &foxglove::pose_in_frame_schema(),
            )?,
            sequence: 0,
        })
    }

    /// Writes the frames the scene has completed ([`Scene::ready`]).
    pub fn write_ready<W: Write + Seek>(&mut self, sink: &mut McapSink<W>) -> Result<(), LogError> {
        let frames = self.scene.ready();
        self.write(sink, frames)
    }

    /// Writes the last frames at the end of a run ([`Scene::finish`]).
    pub fn write_finished<W: Write + Seek>(
        &mut self,
        sink: &mut McapSink<W>,
    ) -> Result<(), LogError> {
        let frames = self.scene.finish();
        self.write(sink, frames)
    }

    fn write<W: Write + Seek>(
        &mut self,
        sink: &mut McapSink<W>,
        frames: Vec<SceneFrame>,
    ) -> Result<(), LogError> {
        for frame in frames {
            let t = frame.log_time_ns;
            sink.write_json(self.update, self.sequence, t, t, &frame.update)?;
            for transform in &frame.transforms {
                sink.write_json(self.transform, self.sequence, t, t, transform)?;
            }
            sink.write_json(self.pose, self.sequence, t, t, &frame.pose)?;
            self.sequence = self.sequence.wrapping_add(1);
        }
        Ok(())
    }
}
