//! Our ROS 2 node: one DDS participant on the configured domain and interfaces, the node in the
//! ROS graph, its background spinner (ROS discovery) on a thread of its own, and the topics our
//! edges use with the ROS 2 default QoS. Dropping it leaves the graph cleanly (the spinner stops
//! with the node, the participant last).

use std::thread::JoinHandle;

use anyhow::{Context as _, Result};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History};
use ros2_client::{
    Context, Message, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription,
};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::config::DdsConfig;

/// Splits a full topic name `/a/b/c` into its namespace `/a/b` and base name `c`.
pub fn split_topic(topic: &str) -> Result<(&str, &str)> {
    anyhow::ensure!(
        topic.starts_with('/') && topic.len() > 1 && !topic.ends_with('/'),
        "topic {topic:?}: a full (absolute) name like /lbr/joint_states"
    );
    let (ns, base) = topic.rsplit_once('/').unwrap_or(("", topic));
    Ok((if ns.is_empty() { "/" } else { ns }, base))
}

/// The ROS 2 default QoS of controllers and broadcasters (SystemDefaultsQoS in rclcpp: reliable,
/// volatile, keep last 10); a reliable writer never blocks on keep-last.
pub fn system_default_qos() -> QosProfile {
    QosProfile::publisher_default()
        .history(History::KeepLast { depth: 10 })
        .durability(Durability::Volatile)
}

/// The node, its participant and its spinner.
pub struct Ros2Node {
    node: Option<Node>,
    spinner: Option<JoinHandle<()>>,
    // Dropped last: the participant outlives its node and the spinner.
    _context: Context,
}

impl Ros2Node {
    /// Joins domain `config.domain_id` on `config.networks` (all if empty) as node
    /// `config.node_namespace`/`config.node_name`.
    pub fn new(config: &DdsConfig) -> Result<Self> {
        let mut builder = DomainParticipantBuilder::new(config.domain_id);
        if !config.networks.is_empty() {
            builder = builder.with_only_networks(config.networks.iter().copied());
        }
        let participant = builder
            .build()
            .with_context(|| format!("DDS participant on domain {}", config.domain_id))?;
        let context = Context::from_domain_participant(participant)
            .map_err(|e| anyhow::anyhow!("ROS 2 context: {e:?}"))?;
        let name = NodeName::new(&config.node_namespace, &config.node_name).map_err(|e| {
            anyhow::anyhow!("node name {}/{}: {e:?}", config.node_namespace, config.node_name)
        })?;
        let mut node = context
            .new_node(name, NodeOptions::new())
            .map_err(|e| anyhow::anyhow!("ROS 2 node: {e:?}"))?;
        let spin = node
            .spinner()
            .map_err(|e| anyhow::anyhow!("ROS 2 spinner: {e:?}"))?
            .spin();
        let spinner = std::thread::Builder::new()
            .name("ros2-spinner".into())
            .spawn(move || {
                if let Err(e) = smol::block_on(spin) {
                    tracing::warn!("the ROS 2 spinner stopped: {e:?}");
                }
            })?;
        Ok(Self {
            node: Some(node),
            spinner: Some(spinner),
            _context: context,
        })
    }

    fn node(&mut self) -> &mut Node {
        self.node.as_mut().expect("the node lives until drop")
    }

    /// A publisher of `T` (ROS type `type_name` = (package, type)) on the full topic name `topic`.
    pub fn publisher<T: Message + Serialize>(
        &mut self,
        topic: &str,
        type_name: (&str, &str),
        qos: &QosProfile,
    ) -> Result<Publisher<T>> {
        let t = self.topic(topic, type_name, qos)?;
        self.node()
            .create_publisher(&t, None)
            .map_err(|e| anyhow::anyhow!("publisher on {topic}: {e:?}"))
    }

    /// A subscription to `T` on `topic`.
    pub fn subscription<T: Message + DeserializeOwned + 'static>(
        &mut self,
        topic: &str,
        type_name: (&str, &str),
        qos: &QosProfile,
    ) -> Result<Subscription<T>> {
        let t = self.topic(topic, type_name, qos)?;
        self.node()
            .create_subscription(&t, None)
            .map_err(|e| anyhow::anyhow!("subscription to {topic}: {e:?}"))
    }

    /// How many remote subscriptions `publisher` (made by this node) is matched with.
    pub fn subscription_count<T: Message>(&self, publisher: &Publisher<T>) -> usize {
        self.node
            .as_ref()
            .map_or(0, |n| publisher.get_subscription_count(n))
    }

    fn topic(
        &mut self,
        topic: &str,
        (package, type_name): (&str, &str),
        qos: &QosProfile,
    ) -> Result<ros2_client::dds::rustdds::Topic> {
        let (ns, base) = split_topic(topic)?;
        let name = Name::new(ns, base).map_err(|e| anyhow::anyhow!("topic name {topic}: {e:?}"))?;
        self.node()
            .create_topic(&name, MessageTypeName::new(package, type_name), qos)
            .map_err(|e| anyhow::anyhow!("topic {topic}: {e:?}"))
    }
}

impl Drop for Ros2Node {
    fn drop(&mut self) {
        // The spinner ends when its node is dropped.
        self.node = None;
        if let Some(s) = self.spinner.take() {
            let _ = s.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_split_into_namespace_and_name() {
        assert_eq!(
            split_topic("/lbr/joint_states").unwrap(),
            ("/lbr", "joint_states")
        );
        assert_eq!(split_topic("/a/b/c").unwrap(), ("/a/b", "c"));
        assert_eq!(split_topic("/chatter").unwrap(), ("/", "chatter"));
        assert!(split_topic("lbr/joint_states").is_err());
        assert!(split_topic("/lbr/").is_err());
    }
}
