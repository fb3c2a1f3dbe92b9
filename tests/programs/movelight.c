/* movelight: a lit sphere and a positional light that orbits it, moved by the modelview matrix in effect at
 * glLightfv(GL_POSITION) (the Red Book's movelight.c, with a white specular highlight added so that GL's half
 * vector shows). The orbit angle is 30 degrees in frame 0 and 60 in frame 1. Immediate mode only: freeglut's
 * glutSolidSphere draws from client arrays. */
#include "two_frames.h"
static float spin = 30.0f;

static void display(void)
{
    const GLfloat light_position[] = {0.0f, 0.0f, 0.0f, 1.0f};
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glPushMatrix();
    glTranslatef(0.0f, 0.0f, -5.0f);
    glPushMatrix();
    glRotatef(spin, 0.0f, 1.0f, 0.0f);
    glTranslatef(0.0f, 0.0f, 1.5f);
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glDisable(GL_LIGHTING); /* the light's marker, unlit */
    glColor3f(1.0f, 1.0f, 0.0f);
    glBegin(GL_POINTS);
    glVertex3f(0.0f, 0.0f, 0.0f);
    glEnd();
    glEnable(GL_LIGHTING);
    glPopMatrix();
    sphere(1.0f, 24, 16);
    glPopMatrix();
    end_frame();
    spin += 30.0f;
}

static void reshape(int w, int h)
{
    glViewport(0, 0, w, h);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glFrustum(-1.0, 1.0, -1.0, 1.0, 3.0, 10.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
}

int main(int argc, char **argv)
{
    const GLfloat white[] = {1.0f, 1.0f, 1.0f, 1.0f};
    open_window(&argc, argv, "movelight", GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glShadeModel(GL_SMOOTH);
    glMaterialfv(GL_FRONT, GL_SPECULAR, white);
    glMaterialf(GL_FRONT, GL_SHININESS, 40.0f);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_DEPTH_TEST);
    run(display, reshape);
    return 0;
}
