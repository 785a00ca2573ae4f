//! The protobuf schema of a Touchline match log (thesis §6.1.1; DESIGN.md
//! "Files and formats" → Logs; docs/LOG_FORMAT.md): one table of messages,
//! fields, units and enums, from which come both the
//! `google.protobuf.FileDescriptorSet` every channel embeds as its schema
//! and the proto3 text in `assets/log/touchline.proto`. A test renders the
//! text and compares it with the file, and another walks every message
//! kind's encoding (net/src/log/proto/) against this table, so the code,
//! the embedded schema and the document cannot drift apart.

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{
    DescriptorProto, EnumDescriptorProto, EnumValueDescriptorProto, FieldDescriptorProto, FileDescriptorProto,
    FileDescriptorSet, OneofDescriptorProto,
};
use std::fmt::Write as _;
use std::sync::OnceLock;

/// The protobuf package of every Touchline log message.
pub const PACKAGE: &str = "touchline.log";
/// The file name inside the descriptor set.
pub const FILE_NAME: &str = "touchline/log.proto";
/// `assets/log/touchline.proto`, which a test keeps equal to [`proto_text`].
pub const PROTO_FILE: &str = include_str!("../../../assets/log/touchline.proto");

/// A field's type in the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Uint32,
    Sint32,
    Sint64,
    Bool,
    String,
    /// Raw bytes, as received.
    Bytes,
    /// A message of this package, by its short name.
    Message(&'static str),
    /// An enum of this package, by its short name.
    Enum(&'static str),
}

/// How many values a field holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Card {
    /// One value; a scalar's default is not written.
    One,
    /// proto3 `optional`: present or absent.
    Optional,
    /// `repeated`; numbers are packed.
    Repeated,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldDef {
    pub name: &'static str,
    pub number: i32,
    pub kind: Kind,
    pub card: Card,
    /// Its meaning and unit, one line.
    pub doc: &'static str,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MessageDef {
    pub name: &'static str,
    pub doc: &'static str,
    pub fields: &'static [FieldDef],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EnumDef {
    pub name: &'static str,
    pub doc: &'static str,
    /// Value names (prefixed with the enum's name, as protobuf scopes enum
    /// values by package), in code order from 0.
    pub values: &'static [&'static str],
}

const fn f(name: &'static str, number: i32, kind: Kind, doc: &'static str) -> FieldDef {
    FieldDef { name, number, kind, card: Card::One, doc }
}

const fn opt(name: &'static str, number: i32, kind: Kind, doc: &'static str) -> FieldDef {
    FieldDef { name, number, kind, card: Card::Optional, doc }
}

const fn rep(name: &'static str, number: i32, kind: Kind, doc: &'static str) -> FieldDef {
    FieldDef { name, number, kind, card: Card::Repeated, doc }
}

use Kind::{Bool, Enum, Message, Sint32, Sint64, Uint32};

/// Every message, in the order of the .proto file: the five channel
/// messages first, each followed by the messages it holds.
pub const MESSAGES: &[MessageDef] = &[
    MessageDef {
        name: "SharedState",
        doc: "Channel /robot/<N>/shared: what robot N shares with its team each period.",
        fields: &[
            f("robot", 1, Message("RobotRecord"), "The robot as it describes itself."),
            f("ball", 2, Message("BallRecord"), "The ball as the robot believes it is."),
            rep("obstacles", 3, Message("ObstacleRecord"), "Obstacles in its world model."),
            f("agent_time_us", 4, Sint64, "Agent time of the cycle that produced it, µs."),
            f("cycle", 5, Uint32, "Agent cycles run so far (a heartbeat)."),
            f("coordination", 6, Message("Coordination"), "Set-piece coordination flags and cover duty."),
        ],
    },
    MessageDef {
        name: "RobotRecord",
        doc: "One robot as it describes itself. Positions field frame, mm; angles mrad.",
        fields: &[
            f("id", 1, Uint32, "Its number within the team, 1-based."),
            f("role", 2, Enum("Role"), "The role it plays."),
            f("behaviour", 3, Enum("Behaviour"), "The action its role chose this cycle."),
            f("team", 4, Enum("TeamColour"), "Its team marker colour."),
            f("goal", 5, Enum("GoalColour"), "The goal it defends."),
            f("x_mm", 6, Sint32, "Pose: position x, mm."),
            f("y_mm", 7, Sint32, "Pose: position y, mm."),
            f("heading_mrad", 8, Sint32, "Pose: heading from the field's x axis, mrad, in (-3142, 3142]."),
            f("vx_mm_s", 9, Sint32, "Linear velocity x, mm/s."),
            f("vy_mm_s", 10, Sint32, "Linear velocity y, mm/s."),
            f("angular_mrad_s", 11, Sint32, "Rotation rate, mrad/s."),
            f("flags", 12, Message("RobotFlags"), "Its internal flags."),
            f("battery_permille", 13, Uint32, "Battery charge, 0..1000 (1/1000)."),
            f("localization_quality_permille", 14, Uint32, "How well its pose fits the seen lines, 0 (lost)..1000."),
            f(
                "formation",
                15,
                Uint32,
                "Index of its formation in its library (0 2-1 diamond, 1 defensive 3-back, 2 attacking 1-2).",
            ),
        ],
    },
    MessageDef {
        name: "RobotFlags",
        doc: "Internal flags of thesis §3.3.3.",
        fields: &[
            f("running", 1, Bool, "The basestation's virtual ON switch."),
            f("role_forced", 2, Bool, "The role was fixed by the basestation."),
            f("coached", 3, Bool, "The coach is steering it."),
            f("fallen", 4, Bool, "It is lying down and waits to get up."),
            f("lost", 5, Bool, "Its localization is lost and searching."),
            f("heading_mismatch", 6, Bool, "Its heading sensor disagrees with the localization."),
        ],
    },
    MessageDef {
        name: "BallRecord",
        doc: "The ball as one robot believes it is, mm.",
        fields: &[
            f("x_mm", 1, Sint32, "Position x, field frame, mm."),
            f("y_mm", 2, Sint32, "Position y, field frame, mm."),
            f("relative_x_mm", 3, Sint32, "Position x, robot frame, mm."),
            f("relative_y_mm", 4, Sint32, "Position y, robot frame, mm."),
            f("vx_mm_s", 5, Sint32, "Velocity x, field frame, mm/s."),
            f("vy_mm_s", 6, Sint32, "Velocity y, field frame, mm/s."),
            f("visible", 7, Bool, "The robot sees it now."),
            f("engaged", 8, Bool, "Held in the robot's grabber (MSL)."),
        ],
    },
    MessageDef {
        name: "ObstacleRecord",
        doc: "One obstacle in a robot's world model, field frame, mm.",
        fields: &[
            f("x_mm", 1, Sint32, "Position x, mm."),
            f("y_mm", 2, Sint32, "Position y, mm."),
            f("id", 3, Uint32, "A team mate's number (1..), or a track id (>= 100)."),
            f("radius_mm", 4, Uint32, "Half its visible width, mm."),
            f("seen", 5, Bool, "Seen by this robot itself (not from a team mate)."),
        ],
    },
    MessageDef {
        name: "Coordination",
        doc: "Set-piece coordination flags (§6.1.1) and the opponent it covers (§4.5.4).",
        fields: &[
            f("pass_line", 1, Enum("PassLine"), "As a receiver: is its pass line free?"),
            opt("pass_to", 2, Uint32, "As the replacer: the team mate it passes to."),
            opt("covering", 3, Uint32, "The opponent it follows, by its own track id."),
        ],
    },
    MessageDef {
        name: "WorldModelDetail",
        doc: "Channel /robot/<N>/detail: how robot N built its world model that cycle.",
        fields: &[
            f("robot", 1, Uint32, "The robot's number."),
            f("agent_time_us", 2, Sint64, "Agent time of the cycle, µs."),
            rep("line_points_cm", 3, Sint32, "Line points the localization used, robot frame, cm: x0, y0, x1, y1, ..."),
            rep("ball_measurements_cm", 4, Sint32, "This cycle's raw ball measurements, robot frame, cm: x0, y0, ..."),
            rep("obstacles", 5, Message("ObstacleOutline"), "Obstacles as the robot built them."),
            rep(
                "trajectory_mm",
                6,
                Sint32,
                "The airborne ball's predicted trajectory, field frame, mm: x0, y0, z0, x1, ...",
            ),
            f("crossing", 7, Message("PointMm"), "Where the flying ball crosses the own goal line; absent if none."),
        ],
    },
    MessageDef {
        name: "ObstacleOutline",
        doc: "One obstacle's visible border, field frame, cm (vision).",
        fields: &[
            f("left_x_cm", 1, Sint32, "Left limit x, cm."),
            f("left_y_cm", 2, Sint32, "Left limit y, cm."),
            f("right_x_cm", 3, Sint32, "Right limit x, cm."),
            f("right_y_cm", 4, Sint32, "Right limit y, cm."),
            f("id", 5, Uint32, "Team-mate number, or track id."),
        ],
    },
    MessageDef {
        name: "PointMm",
        doc: "A point, field frame, mm.",
        fields: &[f("x_mm", 1, Sint32, "x, mm."), f("y_mm", 2, Sint32, "y, mm.")],
    },
    MessageDef {
        name: "RefereeRelay",
        doc: "Channel /station/referee: a referee call the station relayed.",
        fields: &[
            f("robot", 1, Uint32, "The robot it is meant for."),
            f("signal", 2, Message("RefereeSignal"), "The call."),
        ],
    },
    MessageDef {
        name: "RefereeSignal",
        doc: "The referee's current call, as relayed to each robot.",
        fields: &[
            f("phase", 1, Enum("RefereePhase"), "Phase of play."),
            f("set_piece", 2, Enum("SetPiece"), "The restart being prepared or just started."),
            opt("kicker", 3, Enum("TeamColour"), "The team that takes it; absent for a dropped ball."),
            f("score_cyan", 4, Uint32, "Goals of the cyan team."),
            f("score_magenta", 5, Uint32, "Goals of the magenta team."),
            f("penalized", 6, Bool, "This robot is penalised and must stay inactive."),
        ],
    },
    MessageDef {
        name: "CoachMessage",
        doc: "Channel /station/coach: the coach's cover duties the station sent.",
        fields: &[rep("assignments", 1, Message("CoverAssignment"), "One duty per robot.")],
    },
    MessageDef {
        name: "CoverAssignment",
        doc: "One robot's cover duty, field frame, mm.",
        fields: &[
            f("robot", 1, Uint32, "The robot."),
            f("track", 2, Uint32, "The opponent's track id on that robot; 65535 when it does not track it."),
            f("opponent_x_mm", 3, Sint32, "Where the opponent is: x, mm."),
            f("opponent_y_mm", 4, Sint32, "Where the opponent is: y, mm."),
            f("cover_at_x_mm", 5, Sint32, "Where the coach wants the robot: x, mm."),
            f("cover_at_y_mm", 6, Sint32, "Where the coach wants the robot: y, mm."),
        ],
    },
    MessageDef {
        name: "RobotSetup",
        doc: "Channel /station/setup: team control the station sent.",
        fields: &[
            f("robot", 1, Uint32, "The robot it is meant for; 0 for every robot."),
            f("sequence", 2, Uint32, "Rises with each change the station makes."),
            f("team", 3, Enum("TeamColour"), "The team colour to play."),
            f("goal", 4, Enum("GoalColour"), "The goal to defend."),
            f("running", 5, Bool, "The virtual ON/OFF switch."),
            opt("forced_role", 6, Enum("Role"), "A role fixed for tests; absent: the robot chooses."),
            opt("formation", 7, Kind::String, "The formation to play, by name (1..32 bytes); absent: keep its own."),
        ],
    },
    MessageDef {
        name: "HumanoidTelemetry",
        doc: "Channel /robot/<N>/humanoid: a remote-controlled humanoid's report (§6.2.1, §6.2.4).",
        fields: &[
            f("robot", 1, Uint32, "The robot's number."),
            f("time_us", 2, Sint64, "Agent time, µs."),
            f("mode", 3, Enum("RemoteMode"), "Who drives the robot."),
            f("motors", 4, Bool, "The motors are enabled."),
            rep("joints", 5, Message("JointTelemetry"), "Every joint, body-model order."),
            f("roll_mrad", 6, Sint32, "IMU roll, mrad."),
            f("pitch_mrad", 7, Sint32, "IMU pitch, mrad."),
            f("fallen", 8, Bool, "The robot is lying or getting up."),
            f("walk_x_permille", 9, Sint32, "The walk executed: forward fraction, 1/1000."),
            f("walk_y_permille", 10, Sint32, "The walk executed: left fraction, 1/1000."),
            f("walk_theta_permille", 11, Sint32, "The walk executed: turn fraction, 1/1000."),
            f("step_frequency_mhz", 12, Sint32, "The walk executed: step frequency, mHz; 0 stands."),
            opt("slot", 13, Kind::String, "The slot behaviour playing or played last, by name; absent: none."),
            f("keyframe", 14, Uint32, "The slot behaviour's keyframe being moved to, 0-based."),
            f("slot_playing", 15, Bool, "The slot behaviour is playing now."),
            f("cursor_active", 16, Bool, "The cursor drives the robot."),
            f("deadman", 17, Bool, "The cursor's dead-man stop holds the robot."),
            f("cursor_commands", 18, Uint32, "Cursor commands the robot took so far (wraps)."),
            opt(
                "cursor_stamp_us",
                19,
                Sint64,
                "The newest cursor command its body applied: its stamp, µs since the Unix epoch.",
            ),
            opt("cursor_applied_us", 20, Sint64, "When the body applied it, µs since the Unix epoch."),
            f("odometry_x_mm", 21, Sint32, "The walk's dead reckoning since the agent started: x, mm."),
            f("odometry_y_mm", 22, Sint32, "The walk's dead reckoning: y, mm."),
            f("odometry_theta_mrad", 23, Sint32, "The walk's dead reckoning: heading, mrad."),
        ],
    },
    MessageDef {
        name: "CameraRequest",
        doc: "Channel /station/camera: a camera image the station asked a humanoid for (§6.2.2).",
        fields: &[
            f("robot", 1, Uint32, "The robot it is meant for."),
            f("camera", 2, Uint32, "0: the top camera, 1: the bottom one."),
            f("request", 3, Uint32, "Rises with each request."),
            f("reply_port", 4, Uint32, "The station's UDP port the image's chunks go to."),
        ],
    },
    MessageDef {
        name: "JointTelemetry",
        doc: "One joint as the robot reports it.",
        fields: &[
            f("angle_mrad", 1, Sint32, "Measured angle, mrad."),
            f("target_mrad", 2, Sint32, "The target it is driven to, mrad."),
            f("stiffness_permille", 3, Uint32, "Stiffness, 1/1000; 0 is passive."),
        ],
    },
    MessageDef {
        name: "JointsRequest",
        doc: "Channel /station/joints: the joint puppeteer's command the station sent (§6.2.1).",
        fields: &[
            f("robot", 1, Uint32, "The robot it is meant for."),
            f("connected", 2, Bool, "False: the station lets the robot go back to its own play."),
            f("motors", 3, Bool, "The motors' switch."),
            rep("joints", 4, Message("JointSetpoint"), "Setpoints in body-model order."),
        ],
    },
    MessageDef {
        name: "JointSetpoint",
        doc: "One joint's setpoint; a part left out keeps the robot's value.",
        fields: &[
            opt("target_mrad", 1, Sint32, "Target angle, mrad."),
            opt("stiffness_permille", 2, Uint32, "Stiffness as sent, 1/1000 (the robot clamps it to 0..1000)."),
        ],
    },
    MessageDef {
        name: "SlotPlayRequest",
        doc: "Channel /station/slot: a slot behaviour the station sent a robot to play.",
        fields: &[
            f("robot", 1, Uint32, "The robot it is meant for."),
            f("request", 2, Uint32, "Request number: the robot plays each once."),
            f("name", 3, Kind::String, "The behaviour's name; with no keyframes, one the robot knows."),
            rep("keyframes", 4, Message("SlotKeyframe"), "The poses, in order."),
        ],
    },
    MessageDef {
        name: "SlotKeyframe",
        doc: "One pose of a slot behaviour: the joints it moves.",
        fields: &[
            f("duration_ms", 1, Uint32, "Time to reach it from the pose before, ms."),
            rep("joints", 2, Uint32, "Joint indices in the body model."),
            rep("angles_tenth_mrad", 3, Sint32, "Their angles, 0.1 mrad, in the same order."),
        ],
    },
    MessageDef {
        name: "CursorRequest",
        doc: "Channel /station/cursor: the operator's cursor the station sent to one robot (§6.1.2).",
        fields: &[
            f("robot", 1, Uint32, "The robot it drives."),
            f(
                "wheels",
                2,
                Message("CursorWheels"),
                "Wheeled motion; absent with walk present (both absent: stand still).",
            ),
            f("walk", 3, Message("CursorWalk"), "Humanoid walk; absent for a wheeled motion."),
            f("strike", 4, Message("CursorStrike"), "A kick or pass to take once the barrier is active; absent: none."),
            opt("slot", 5, Kind::String, "A slot behaviour to play, by name (1..32 bytes)."),
            f("request", 6, Uint32, "Rises with each new strike or slot the operator asks for."),
            f("grabber", 7, Enum("GrabberMode"), "The grabber motors' mode."),
            opt("calibrate", 8, Enum("GrabberCalibration"), "Take the arms' present raw positions as low or high."),
        ],
    },
    MessageDef {
        name: "MslTelemetry",
        doc: "Channel /robot/<N>/telemetry: robot N's body and cursor state (§6.1.2).",
        fields: &[
            f("robot", 1, Uint32, "The robot."),
            f("time_us", 2, Sint64, "Body clock of the frame it describes, µs."),
            rep("batteries", 3, Message("Battery"), "Each battery."),
            f("compass_mrad", 4, Sint32, "The raw electronic compass, mrad."),
            f("imu_yaw_mrad", 5, Sint32, "The IMU's yaw, mrad."),
            f("odometry_x_mm", 6, Sint32, "Odometry summed since the agent started: x, mm."),
            f("odometry_y_mm", 7, Sint32, "Odometry summed: y, mm."),
            f("odometry_theta_mrad", 8, Sint32, "Odometry summed: turn, mrad, not wrapped."),
            f("vx_mm_s", 9, Sint32, "Measured velocity, robot frame: forward, mm/s."),
            f("vy_mm_s", 10, Sint32, "Measured velocity: leftward, mm/s."),
            f("omega_mrad_s", 11, Sint32, "Measured rotation rate, mrad/s."),
            f("kicker_mv", 12, Sint32, "The kicker capacitors' voltage, mV."),
            f("kicker_ready", 13, Bool, "Charged enough to kick."),
            f("grabber", 14, Enum("GrabberMode"), "The grabber motors' mode."),
            rep("arms", 15, Message("GrabberArm"), "The left and right grabber arm."),
            f("barrier", 16, Bool, "Both arms beyond the barrier share of their travel: a ball held."),
            f("cursor", 17, Message("CursorState"), "The Cursor role as the robot runs it."),
        ],
    },
    MessageDef {
        name: "Battery",
        doc: "One battery.",
        fields: &[f("mv", 1, Sint32, "Voltage, mV."), f("charge_permille", 2, Uint32, "Charge left, 0..1000.")],
    },
    MessageDef {
        name: "GrabberArm",
        doc: "One grabber arm: its raw position and calibration, in hundredths of a raw count.",
        fields: &[
            f("raw_centi", 1, Sint32, "Raw position."),
            f("low_centi", 2, Sint32, "Calibrated rest position."),
            f("high_centi", 3, Sint32, "Calibrated ball-inside position."),
        ],
    },
    MessageDef {
        name: "CursorState",
        doc: "The robot's Cursor role.",
        fields: &[
            f("active", 1, Bool, "Fresh cursor commands steer the robot."),
            f("deadman", 2, Bool, "The dead-man stop holds it: the commands stopped."),
            f("request", 3, Uint32, "The newest strike or slot request taken."),
            f("commands", 4, Uint32, "Cursor commands taken so far."),
            f("commanded_vx_mm_s", 5, Sint32, "The velocity it asks of its body: forward, mm/s."),
            f("commanded_vy_mm_s", 6, Sint32, "Leftward, mm/s."),
            f("commanded_omega_mrad_s", 7, Sint32, "Rotation rate, mrad/s."),
            opt(
                "applied_stamp_us",
                8,
                Sint64,
                "The station's stamp of the newest command the body applied, µs since the epoch.",
            ),
            opt("applied_at_us", 9, Sint64, "The body's wall clock when it applied it, µs since the epoch."),
        ],
    },
    MessageDef {
        name: "CursorWheels",
        doc: "Wanted velocity in the robot frame (x forward, y left).",
        fields: &[
            f("vx_mm_s", 1, Sint32, "Forward speed, mm/s."),
            f("vy_mm_s", 2, Sint32, "Leftward speed, mm/s."),
            f("omega_mrad_s", 3, Sint32, "Counter-clockwise rotation rate, mrad/s."),
        ],
    },
    MessageDef {
        name: "CursorWalk",
        doc: "Omnidirectional walk: fractions of the largest step and the step frequency.",
        fields: &[
            f("x_permille", 1, Sint32, "Forward step fraction, -1000..1000."),
            f("y_permille", 2, Sint32, "Leftward step fraction, -1000..1000."),
            f("theta_permille", 3, Sint32, "Turning step fraction, -1000..1000."),
            f("step_mhz", 4, Uint32, "Step frequency, mHz."),
        ],
    },
    MessageDef {
        name: "CursorStrike",
        doc: "A kick or a pass with its power.",
        fields: &[f("pass", 1, Bool, "A pass; false: a kick."), f("power_permille", 2, Uint32, "Power, 0..1000.")],
    },
    MessageDef {
        name: "MonitorDatagram",
        doc: "Channel /station/monitor: one datagram the league monitor received, as it came.",
        fields: &[
            f("channel", 1, Enum("MonitorChannel"), "The monitor's socket it came in on."),
            f("team", 2, Uint32, "The team number of the message port (team messages only)."),
            f(
                "data",
                3,
                Kind::Bytes,
                "The bytes: a control packet, a forwarded status (robot IPv4, then its return packet), a team message.",
            ),
        ],
    },
];

/// Every enum, values in code order (`Role::code()` and alike).
pub const ENUMS: &[EnumDef] = &[
    EnumDef {
        name: "Role",
        doc: "The role a robot plays (§3.2.1.4, §5.1.1).",
        values: &[
            "ROLE_NONE",
            "ROLE_GOALIE",
            "ROLE_STRIKER",
            "ROLE_MIDFIELDER",
            "ROLE_PENALIZED",
            "ROLE_PENALTY",
            "ROLE_STRIKER_DUMMY",
            "ROLE_KICKOFF_KICK",
            "ROLE_REPLACER",
            "ROLE_RECEIVER",
        ],
    },
    EnumDef {
        name: "Behaviour",
        doc: "The action a role chose this cycle.",
        values: &[
            "BEHAVIOUR_STOP",
            "BEHAVIOUR_MOVE_TO_POINT",
            "BEHAVIOUR_MOVE_TO_BALL",
            "BEHAVIOUR_DRIBBLE",
            "BEHAVIOUR_KICK",
            "BEHAVIOUR_GUARD",
            "BEHAVIOUR_PASS",
            "BEHAVIOUR_COVER",
            "BEHAVIOUR_RELOCALIZE",
        ],
    },
    EnumDef {
        name: "TeamColour",
        doc: "MSL team marker colour.",
        values: &["TEAM_COLOUR_CYAN", "TEAM_COLOUR_MAGENTA"],
    },
    EnumDef {
        name: "GoalColour",
        doc: "The goal a team defends, by colour.",
        values: &["GOAL_COLOUR_YELLOW", "GOAL_COLOUR_BLUE"],
    },
    EnumDef {
        name: "PassLine",
        doc: "A receiver's judgement of the line from the ball to itself.",
        values: &["PASS_LINE_NONE", "PASS_LINE_FREE", "PASS_LINE_OCCUPIED"],
    },
    EnumDef {
        name: "RefereePhase",
        doc: "Phase of play as the referee called it.",
        values: &["REFEREE_PHASE_STOP", "REFEREE_PHASE_PREPARE", "REFEREE_PHASE_PLAY"],
    },
    EnumDef {
        name: "SetPiece",
        doc: "The restart the referee is preparing or has started.",
        values: &[
            "SET_PIECE_KICK_OFF",
            "SET_PIECE_THROW_IN",
            "SET_PIECE_GOAL_KICK",
            "SET_PIECE_FREE_KICK",
            "SET_PIECE_CORNER_KICK",
            "SET_PIECE_PENALTY",
            "SET_PIECE_DROP_BALL",
        ],
    },
    EnumDef {
        name: "RemoteMode",
        doc: "Who drives a humanoid: its own play, the joint puppeteer or the cursor.",
        values: &["REMOTE_MODE_AUTONOMOUS", "REMOTE_MODE_PUPPETEER", "REMOTE_MODE_CURSOR"],
    },
    EnumDef {
        name: "GrabberMode",
        doc: "How the grabber motors run (§6.1.2.1).",
        values: &["GRABBER_MODE_OFF", "GRABBER_MODE_GRAB", "GRABBER_MODE_HOLD", "GRABBER_MODE_RELEASE"],
    },
    EnumDef {
        name: "GrabberCalibration",
        doc: "Which calibrated position of the grabber arms to take from their present raw positions.",
        values: &["GRABBER_CALIBRATION_LOW", "GRABBER_CALIBRATION_HIGH"],
    },
    EnumDef {
        name: "MonitorChannel",
        doc: "The league monitor's sockets: GameController control packets, forwarded status, team messages.",
        values: &["MONITOR_CHANNEL_CONTROL", "MONITOR_CHANNEL_STATUS", "MONITOR_CHANNEL_TEAM_MESSAGE"],
    },
];

/// The table's message of that short name.
pub fn message_def(name: &str) -> Option<&'static MessageDef> {
    MESSAGES.iter().find(|m| m.name == name)
}

/// The table's enum of that short name.
pub fn enum_def(name: &str) -> Option<&'static EnumDef> {
    ENUMS.iter().find(|e| e.name == name)
}

fn type_name(short: &str) -> String {
    format!(".{PACKAGE}.{short}")
}

fn field_proto(field: &FieldDef, oneofs: &mut Vec<OneofDescriptorProto>) -> FieldDescriptorProto {
    let (ty, type_name) = match field.kind {
        Kind::Uint32 => (Type::Uint32, None),
        Kind::Sint32 => (Type::Sint32, None),
        Kind::Sint64 => (Type::Sint64, None),
        Kind::Bool => (Type::Bool, None),
        Kind::String => (Type::String, None),
        Kind::Bytes => (Type::Bytes, None),
        Kind::Message(m) => (Type::Message, Some(self::type_name(m))),
        Kind::Enum(e) => (Type::Enum, Some(self::type_name(e))),
    };
    let mut proto = FieldDescriptorProto {
        name: Some(field.name.to_string()),
        number: Some(field.number),
        label: Some(if field.card == Card::Repeated { Label::Repeated } else { Label::Optional } as i32),
        r#type: Some(ty as i32),
        type_name,
        json_name: Some(json_name(field.name)),
        ..FieldDescriptorProto::default()
    };
    if field.card == Card::Optional {
        // proto3 `optional` is a synthetic one-field oneof named `_<field>`.
        proto.proto3_optional = Some(true);
        proto.oneof_index = Some(oneofs.len() as i32);
        oneofs.push(OneofDescriptorProto { name: Some(format!("_{}", field.name)), ..Default::default() });
    }
    proto
}

/// protoc's lowerCamelCase JSON name of a field.
pub(crate) fn json_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    let mut upper = false;
    for c in name.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// The descriptor of the whole schema file.
pub fn file_descriptor() -> FileDescriptorProto {
    let message_type = MESSAGES
        .iter()
        .map(|m| {
            let mut oneofs = Vec::new();
            let field = m.fields.iter().map(|f| field_proto(f, &mut oneofs)).collect();
            DescriptorProto { name: Some(m.name.to_string()), field, oneof_decl: oneofs, ..DescriptorProto::default() }
        })
        .collect();
    let enum_type = ENUMS
        .iter()
        .map(|e| EnumDescriptorProto {
            name: Some(e.name.to_string()),
            value: e
                .values
                .iter()
                .enumerate()
                .map(|(i, v)| EnumValueDescriptorProto {
                    name: Some(v.to_string()),
                    number: Some(i as i32),
                    ..Default::default()
                })
                .collect(),
            ..EnumDescriptorProto::default()
        })
        .collect();
    FileDescriptorProto {
        name: Some(FILE_NAME.to_string()),
        package: Some(PACKAGE.to_string()),
        message_type,
        enum_type,
        syntax: Some("proto3".to_string()),
        ..FileDescriptorProto::default()
    }
}

/// The serialized `google.protobuf.FileDescriptorSet` that is every
/// channel's MCAP schema data (schema encoding `protobuf`).
pub fn descriptor_set_bytes() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| FileDescriptorSet { file: vec![file_descriptor()] }.encode_to_vec())
}

/// The fully-qualified name of a message of the package (an MCAP schema name).
pub fn full_name(short: &str) -> String {
    format!("{PACKAGE}.{short}")
}

fn scalar_name(ty: Type) -> &'static str {
    match ty {
        Type::Uint32 => "uint32",
        Type::Sint32 => "sint32",
        Type::Sint64 => "sint64",
        Type::Bool => "bool",
        Type::String => "string",
        Type::Int32 => "int32",
        Type::Int64 => "int64",
        Type::Uint64 => "uint64",
        Type::Fixed32 => "fixed32",
        Type::Fixed64 => "fixed64",
        Type::Sfixed32 => "sfixed32",
        Type::Sfixed64 => "sfixed64",
        Type::Double => "double",
        Type::Float => "float",
        Type::Bytes => "bytes",
        Type::Group | Type::Message | Type::Enum => "?",
    }
}

/// The proto3 text of a file descriptor, with the table's comments:
/// what `assets/log/touchline.proto` holds.
pub fn proto_text(file: &FileDescriptorProto) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = render(file, &mut out);
    out
}

fn render(file: &FileDescriptorProto, out: &mut String) -> std::fmt::Result {
    writeln!(out, "// The messages of a Touchline match log (docs/LOG_FORMAT.md): MCAP message")?;
    writeln!(out, "// encoding `protobuf`, each channel's schema this file's FileDescriptorSet.")?;
    writeln!(out, "// Generated from net/src/log_schema.rs; a test keeps the two equal.")?;
    writeln!(out, "// Fixed-point units are in the field names: _mm millimetres, _cm centimetres,")?;
    writeln!(out, "// _mrad milliradians, _s per second, _us microseconds, _permille 1/1000,")?;
    writeln!(out, "// _mhz millihertz, _mv millivolts, _centi 1/100 of a raw count.")?;
    writeln!(out)?;
    writeln!(out, "syntax = \"{}\";", file.syntax())?;
    writeln!(out)?;
    writeln!(out, "package {};", file.package())?;
    let prefix = format!(".{}.", file.package());
    for m in &file.message_type {
        writeln!(out)?;
        if let Some(def) = message_def(m.name()) {
            writeln!(out, "// {}", def.doc)?;
        }
        writeln!(out, "message {} {{", m.name())?;
        for field in &m.field {
            let doc = message_def(m.name())
                .and_then(|d| d.fields.iter().find(|f| f.name == field.name()))
                .map_or("", |f| f.doc);
            writeln!(out, "  // {doc}")?;
            let label = if field.label() == Label::Repeated {
                "repeated "
            } else if field.proto3_optional() {
                "optional "
            } else {
                ""
            };
            let ty = match field.r#type() {
                Type::Message | Type::Enum => field.type_name().strip_prefix(&prefix).unwrap_or(field.type_name()),
                other => scalar_name(other),
            };
            writeln!(out, "  {label}{ty} {} = {};", field.name(), field.number())?;
        }
        writeln!(out, "}}")?;
    }
    for e in &file.enum_type {
        writeln!(out)?;
        if let Some(def) = enum_def(e.name()) {
            writeln!(out, "// {}", def.doc)?;
        }
        writeln!(out, "enum {} {{", e.name())?;
        for v in &e.value {
            writeln!(out, "  {} = {};", v.name(), v.number())?;
        }
        writeln!(out, "}}")?;
    }
    Ok(())
}

/// Where a protobuf encoding breaks the table.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum WireMismatch {
    #[error("{message}: field {number} is not in the schema")]
    UnknownField { message: String, number: u64 },
    #[error("{message}.{field}: wire type {found}, the schema says {expected}")]
    WireType { message: String, field: &'static str, found: u8, expected: u8 },
    #[error("{message}.{field}: written twice")]
    Twice { message: String, field: &'static str },
    #[error("{message}: truncated at byte {at}")]
    Truncated { message: String, at: usize },
    #[error("{0}: not a message of the schema")]
    NoSuchMessage(String),
}

fn varint(bytes: &[u8], at: &mut usize) -> Option<u64> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let b = *bytes.get(*at)?;
        *at += 1;
        v |= u64::from(b & 0x7f) << shift;
        if b & 0x80 == 0 {
            return Some(v);
        }
    }
    None
}

const WIRE_VARINT: u8 = 0;
const WIRE_LEN: u8 = 2;

/// Walks an encoded `message` against the table: every field must be one
/// of its fields with the wire type its kind has, singular fields at most
/// once; nested messages are walked too. Collects `Message.field` of each
/// field found into `seen`, so that a set of samples can show every field
/// of the table is written.
pub fn walk(message: &str, bytes: &[u8], seen: &mut std::collections::BTreeSet<String>) -> Result<(), WireMismatch> {
    let def = message_def(message).ok_or_else(|| WireMismatch::NoSuchMessage(message.to_string()))?;
    let truncated = |at| WireMismatch::Truncated { message: message.to_string(), at };
    let mut at = 0;
    let mut once = std::collections::BTreeSet::new();
    while at < bytes.len() {
        let key = varint(bytes, &mut at).ok_or_else(|| truncated(at))?;
        let (number, wire) = (key >> 3, (key & 7) as u8);
        let field = def
            .fields
            .iter()
            .find(|f| f.number as u64 == number)
            .ok_or_else(|| WireMismatch::UnknownField { message: message.to_string(), number })?;
        let length_delimited = matches!(field.kind, Kind::Message(_) | Kind::String | Kind::Bytes);
        let scalar_repeated = field.card == Card::Repeated && !length_delimited;
        let expected = match field.kind {
            _ if length_delimited => WIRE_LEN,
            _ if scalar_repeated => WIRE_LEN,
            _ => WIRE_VARINT,
        };
        if wire != expected {
            return Err(WireMismatch::WireType {
                message: message.to_string(),
                field: field.name,
                found: wire,
                expected,
            });
        }
        if field.card != Card::Repeated && !once.insert(field.number) {
            return Err(WireMismatch::Twice { message: message.to_string(), field: field.name });
        }
        seen.insert(format!("{message}.{}", field.name));
        if wire == WIRE_VARINT {
            varint(bytes, &mut at).ok_or_else(|| truncated(at))?;
            continue;
        }
        let len = usize::try_from(varint(bytes, &mut at).ok_or_else(|| truncated(at))?).map_err(|_| truncated(at))?;
        let body = bytes.get(at..at.checked_add(len).ok_or_else(|| truncated(at))?).ok_or_else(|| truncated(at))?;
        at += len;
        match field.kind {
            Kind::Message(inner) => walk(inner, body, seen)?,
            Kind::String | Kind::Bytes => {}
            _ => {
                // A packed run of varints.
                let mut i = 0;
                while i < body.len() {
                    varint(body, &mut i).ok_or_else(|| truncated(at))?;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `TOUCHLINE_WRITE_PROTO=1 cargo test -p touchline-net the_proto_file` rewrites the file.
    #[test]
    fn the_proto_file_is_the_descriptor_rendered() {
        let text = proto_text(&file_descriptor());
        if std::env::var_os("TOUCHLINE_WRITE_PROTO").is_some() {
            std::fs::write(concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/log/touchline.proto"), &text).unwrap();
        }
        assert_eq!(PROTO_FILE, text, "assets/log/touchline.proto differs from net/src/log_schema.rs");
    }

    #[test]
    fn the_table_is_a_valid_proto3_schema() {
        for m in MESSAGES {
            let mut numbers = std::collections::BTreeSet::new();
            let mut names = std::collections::BTreeSet::new();
            for field in m.fields {
                assert!(numbers.insert(field.number) && names.insert(field.name), "{}.{}", m.name, field.name);
                assert!((1..19_000).contains(&field.number));
                match field.kind {
                    Kind::Message(t) => {
                        assert!(message_def(t).is_some(), "{}.{}: {t}", m.name, field.name);
                        assert_ne!(field.card, Card::Optional, "a message has presence already");
                    }
                    Kind::Enum(t) => assert!(enum_def(t).is_some(), "{}.{}: {t}", m.name, field.name),
                    _ => {}
                }
                // A unit in the name of every fixed-point number.
                if matches!(field.kind, Kind::Sint32 | Kind::Sint64) {
                    assert!(
                        ["_mm", "_cm", "_mrad", "_mm_s", "_mrad_s", "_us", "_permille", "_mhz", "mv", "_centi"]
                            .iter()
                            .any(|u| field.name.ends_with(u)),
                        "{}.{}",
                        m.name,
                        field.name
                    );
                }
            }
        }
        // protobuf scopes enum values by package: they must all differ.
        let mut values = std::collections::BTreeSet::new();
        for e in ENUMS {
            assert!(!e.values.is_empty());
            for v in e.values {
                assert!(values.insert(*v), "{v}");
            }
        }
        let all: Vec<_> = MESSAGES.iter().map(|m| m.name).chain(ENUMS.iter().map(|e| e.name)).collect();
        let unique: std::collections::BTreeSet<_> = all.iter().collect();
        assert_eq!(unique.len(), all.len());
    }

    #[test]
    fn the_descriptor_set_decodes_back_to_the_file() {
        let set = FileDescriptorSet::decode(descriptor_set_bytes()).unwrap();
        assert_eq!(set.file, vec![file_descriptor()]);
        let file = &set.file[0];
        let coordination = file.message_type.iter().find(|m| m.name() == "Coordination").unwrap();
        let pass_to = coordination.field.iter().find(|f| f.name() == "pass_to").unwrap();
        assert!(pass_to.proto3_optional());
        assert_eq!(coordination.oneof_decl[pass_to.oneof_index() as usize].name(), "_pass_to");
        let robot = file.message_type.iter().find(|m| m.name() == "SharedState").unwrap();
        assert_eq!(robot.field[0].type_name(), ".touchline.log.RobotRecord");
        assert_eq!(json_name("localization_quality_permille"), "localizationQualityPermille");
    }

    #[test]
    fn the_walk_finds_what_breaks_the_table() {
        let mut seen = std::collections::BTreeSet::new();
        // PointMm { x_mm: 1 (zigzag 2) }.
        assert_eq!(walk("PointMm", &[0x08, 0x02], &mut seen), Ok(()));
        assert!(seen.contains("PointMm.x_mm"));
        assert!(matches!(walk("PointMm", &[0x18, 0x02], &mut seen), Err(WireMismatch::UnknownField { number: 3, .. })));
        assert!(matches!(walk("PointMm", &[0x0a, 0x00], &mut seen), Err(WireMismatch::WireType { .. })));
        assert!(matches!(walk("PointMm", &[0x08, 0x02, 0x08, 0x04], &mut seen), Err(WireMismatch::Twice { .. })));
        assert!(matches!(walk("PointMm", &[0x08, 0x82], &mut seen), Err(WireMismatch::Truncated { .. })));
        assert!(matches!(walk("Nothing", &[], &mut seen), Err(WireMismatch::NoSuchMessage(_))));
        // A nested message is walked too.
        assert!(matches!(
            walk("WorldModelDetail", &[0x3a, 0x02, 0x18, 0x00], &mut seen),
            Err(WireMismatch::UnknownField { .. })
        ));
    }
}
