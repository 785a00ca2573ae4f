//! The examples `touchline help COMMAND` shows under each command's options:
//! what a newcomer types first, on the built-in demo team (all on loopback).

pub(super) const STATION: &str = "\
Examples:
  touchline station                                  the window on the team's robots
  touchline station --headless --seconds 30 --json   listen, then report what was heard
  touchline station --headless --log-dir logs/       record until SIGTERM, merged on exit
  touchline station --refbox 127.0.0.1:28097         be the MSL RefBox's client
  touchline station --monitor 127.0.0.1              watch a GameController's league
  touchline station --layout drive                   the window laid out to drive one robot
  touchline station --open match.mcap                the window replaying a log";

pub(super) const AGENT: &str = "\
Examples:
  touchline sim &                                    the bodies first
  touchline agent --robot 1                          robot 1's agent until SIGTERM
  touchline agent --robot 2 --seconds 20 --json      20 s, then its report
  touchline agent --robot 3 --gamecontroller         obey the GameController too
  touchline agent --robot 1 --netem loss=20%,delay=30   a faulty field network
  touchline agent --league spl --robot 1             a NAO's agent on `sim --league spl`
  touchline agent --league spl --robot 1 --body lola  on a NAO V6, through LoLA at /tmp/robocup
  touchline agent --league spl --robot 1 --camera camera_robot1.toml   with its calibration";

pub(super) const MONITOR: &str = "\
Examples:
  touchline sim &
  touchline monitor --robots 1,2,3                   run and supervise three agents
  touchline monitor --robots 1,2 --seconds 60 --json
  touchline monitor --league spl --robots 1,2,3,4,5  humanoid agents";

pub(super) const SIM: &str = "\
Examples:
  touchline sim                                      serve the team's bodies until SIGTERM
  touchline sim --seconds 60 --seed 7 --json         one minute, then its report
  touchline sim --refbox 127.0.0.1:28097             let a RefBox call the game
  touchline sim --league spl                         five NAO bodies on the RTDB
  touchline sim --league spl --lola /tmp/nao         the NAOs as LoLA: /tmp/nao/robocup-N";

pub(super) const MATCH: &str = "\
Examples:
  touchline match --seconds 600 --seed 1 --json      ten minutes, world-model figures
  touchline match --league spl --seconds 120 --json  an SPL match of NAOs
  touchline match --scenario kidnap --seconds 600 --json
  touchline match --scenario lob --json";

pub(super) const LOAD: &str = "\
Examples:
  touchline load --robots 10 --rate 100 --seconds 10 --json
  touchline load --robots 5 --no-ui --netem loss=10%
  touchline load --robots 10 --layout match --plots 3 --all-layers --json
  touchline load --scrub 60 --frames 1200 --json";

pub(super) const SONAR: &str = "\
Examples:
  touchline sonar --scenario 1 --json                scenario 1, first configuration
  touchline sonar --scenario 2 --sections 8 --opening 1.0 --runs 8
  touchline sonar --table                            tables 4.9-4.11";

pub(super) const DRIVE: &str = "\
Examples:
  touchline sim & touchline agent --robot 2 &        a robot to drive
  touchline drive --robot 2 --vx 0.5 --seconds 2     half a metre a second, two seconds
  touchline drive --robot 2 --omega 1.0 --json       turn on the spot, figures as JSON
  touchline drive --league spl --robot 1 --vx 0.6 --step-hz 2   walk a NAO at 60 % of its step";

pub(super) const KICK_CALIBRATE: &str = "\
Examples:
  touchline kick calibrate                           the calibration file's robot
  touchline kick calibrate --robot 3 --json
  touchline kick calibrate --robot 3 --out my-kick/robot3.toml";

pub(super) const CALIBRATE: &str = "\
Examples:
  touchline calibrate --sim --json                   fit a simulated NAO's camera offsets
  touchline calibrate --sim --figures --json         ground error and pose synchronisation";

pub(super) const VISION: &str = "\
Examples:
  touchline vision frame.png                         line, obstacle, ball and post pixels
  touchline vision a.png b.jpg --json                one JSON object an image
  touchline vision raw.yuv --size 640x480 --camera bottom --colour-table venue.toml
  touchline vision img.png --mask img_mask.png --draw out/ --json   scored, and drawn";

pub(super) const RENDER: &str = "\
Examples:
  touchline render --panel basestation --out basestation.png
  touchline render --panel world-model --warmup 8 --out wm.png
  touchline render --panel puppeteer --out puppeteer.png
  touchline render --layout match --out match.png
  touchline render --layout replay --warmup 20 --out replay.png
  touchline render --layout calibrate --spl --out calibrate.png";

pub(super) const REFEREE_DECODE: &str = "\
Examples:
  touchline referee capture --seconds 10 -o packets/   capture some packets first
  touchline referee decode packets/0001-control-v18.bin
  touchline referee decode packets/0001-control-v18.bin --json";

pub(super) const REFEREE_CAPTURE: &str = "\
Examples:
  touchline referee serve --league spl --fast &        a GameController on loopback
  touchline referee capture --seconds 10 -o packets/   what a robot hears on 3838
  touchline referee capture --listen 127.0.0.1:3838 --listen 127.0.0.1:3939 -o packets/";

pub(super) const REFEREE_SERVE: &str = "\
Examples:
  touchline referee serve --league msl               a RefBox playing its script
  touchline referee serve --league spl --fast --seconds 120 --json
  touchline referee serve --league hsl --gc-version 19";

pub(super) const LOG_INFO: &str = "\
Examples:
  touchline log info logs/match-20261221-140000.mcap
  touchline log info logs/match-20261221-140000.mcap --json";

pub(super) const LOG_RECOVER: &str = "\
Examples:
  touchline log recover logs/ -o crashed.mcap         after a crash: rebuild from the segments";

pub(super) const LOG_CLIP: &str = "\
Examples:
  touchline log clip match.mcap --from 600 --to 660 -o goal.mcap   a minute, with its starting state";

pub(super) const LOG_EXPORT: &str = "\
Examples:
  touchline log export --foxglove match.mcap -o match-foxglove.mcap
  touchline log export --foxglove match.mcap -o small.mcap --drop-original --json";

pub(super) const LOG_FIGURES: &str = "\
Examples:
  touchline log figures                              the one-hour figures, JSON
  touchline log figures --minutes 5 --dir /tmp/figures";

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    const ALL: [&str; 20] = [
        STATION,
        AGENT,
        MONITOR,
        SIM,
        MATCH,
        LOAD,
        SONAR,
        DRIVE,
        KICK_CALIBRATE,
        CALIBRATE,
        VISION,
        RENDER,
        REFEREE_DECODE,
        REFEREE_CAPTURE,
        REFEREE_SERVE,
        LOG_INFO,
        LOG_RECOVER,
        LOG_CLIP,
        LOG_EXPORT,
        LOG_FIGURES,
    ];

    /// The command lines of an example text: each `touchline ...` up to its
    /// comment (two spaces or more), split at `&`.
    fn command_lines(text: &str) -> Vec<Vec<String>> {
        text.lines()
            .map(str::trim)
            .filter(|l| l.starts_with("touchline"))
            .flat_map(|l| {
                let command = l.split("  ").next().unwrap_or(l);
                command
                    .split('&')
                    .map(|c| c.split_whitespace().map(String::from).collect::<Vec<_>>())
                    .collect::<Vec<_>>()
            })
            .filter(|words| !words.is_empty())
            .collect()
    }

    #[test]
    fn every_example_is_a_command_line_the_parser_takes() {
        let mut checked = 0;
        for text in ALL {
            assert!(text.starts_with("Examples:\n"), "{text}");
            for words in command_lines(text) {
                if let Err(e) = super::super::Cli::try_parse_from(&words) {
                    panic!("example {words:?} does not parse: {e}");
                }
                checked += 1;
            }
        }
        assert!(checked >= 40, "only {checked} examples");
    }
}
