//! Camera images from humanoid robots, on request: the camera-calibration
//! panel's live feed from a robot process over the team network (thesis
//! §6.2.2, issue 21). The station asks with a signed request naming the
//! camera and this feed's own UDP port; the robot's body grabs one image
//! and its agent sends the PNG back in chunks to that port, so that the
//! images never crowd the team socket. The newest whole image of each
//! robot is kept for the view.

use std::io::ErrorKind;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::{self, Body, CameraImageMessage, CameraRequest, ImageAssembler, MAX_DATAGRAM};

pub struct CameraFeed {
    ip: IpAddr,
    socket: Option<UdpSocket>,
    next_request: u32,
    assembler: ImageAssembler,
    /// Datagrams on the feed's port that were no camera chunk.
    pub rejected: u64,
}

impl CameraFeed {
    /// A feed that will listen on `ip` (the station's), once asked for an image.
    pub fn new(ip: IpAddr) -> Self {
        Self { ip, socket: None, next_request: 1, assembler: ImageAssembler::default(), rejected: 0 }
    }

    fn socket(&mut self) -> std::io::Result<&UdpSocket> {
        if self.socket.is_none() {
            let s = UdpSocket::bind(SocketAddr::new(self.ip, 0))?;
            s.set_nonblocking(true)?;
            self.socket = Some(s);
        }
        Ok(self.socket.as_ref().expect("bound above"))
    }

    /// The next request for one image of robot `robot`'s `camera`.
    pub fn request(&mut self, robot: RobotId, camera: CameraId) -> std::io::Result<CameraRequest> {
        let reply_port = self.socket()?.local_addr()?.port();
        let request = self.next_request;
        self.next_request = self.next_request.wrapping_add(1).max(1);
        Ok(CameraRequest { robot, camera, request, reply_port })
    }

    /// The images completed since the last call.
    pub fn poll(&mut self) -> Vec<CameraImageMessage> {
        let Some(socket) = self.socket.as_ref() else { return Vec::new() };
        let mut buf = [0u8; MAX_DATAGRAM + 1];
        let mut done = Vec::new();
        loop {
            match socket.recv_from(&mut buf) {
                Ok((n, _)) => match codec::decode(&buf[..n]) {
                    Ok(codec::Datagram { body: Body::CameraChunk(c), .. }) => done.extend(self.assembler.push(c)),
                    _ => self.rejected += 1,
                },
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                // An ICMP error from an earlier send, or the like: nothing to read now.
                Err(_) => break,
            }
        }
        done
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::humanoid::camera_pose::ImuAngles;

    #[test]
    fn chunks_sent_to_the_reply_port_become_the_image() {
        let mut feed = CameraFeed::new("127.0.0.1".parse().unwrap());
        assert!(feed.poll().is_empty(), "nothing asked, nothing bound");
        let req = feed.request(2, CameraId::Top).unwrap();
        assert_eq!(feed.request(2, CameraId::Top).unwrap().request, req.request + 1);
        let image = CameraImageMessage {
            robot: 2,
            camera: CameraId::Top,
            request: req.request,
            capture_time: 3.0,
            neck: [0.125, 0.25],
            imu: ImuAngles::default(),
            png: vec![7; 3000],
        };
        let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = SocketAddr::new("127.0.0.1".parse().unwrap(), req.reply_port);
        for c in codec::chunk_image(&image).unwrap() {
            robot.send_to(&codec::encode_camera_chunk(&c, 0), to).unwrap();
        }
        robot.send_to(b"not a chunk", to).unwrap();
        let end = std::time::Instant::now() + std::time::Duration::from_secs(5);
        let mut got = Vec::new();
        while got.is_empty() && std::time::Instant::now() < end {
            got = feed.poll();
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(got, vec![image]);
        std::thread::sleep(std::time::Duration::from_millis(20));
        feed.poll();
        assert_eq!(feed.rejected, 1);
    }
}
