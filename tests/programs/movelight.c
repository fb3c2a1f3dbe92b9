/* movelight: a lit sphere and a positional light that orbits it, moved by the modelview matrix in effect at
 * glLightfv(GL_POSITION) (the Red Book's movelight.c, with a white specular highlight added so that GL's half
 * vector shows). The orbit angle is 30 degrees in frame 0 and 60 in frame 1. Immediate mode only: freeglut's
 * glutSolidSphere draws from client arrays. */
#include <GL/freeglut.h>
#include <math.h>

#define PI 3.14159265f

static int frames = 0;
static float spin = 30.0f;

/* A sphere of radius r as triangle strips between latitude rings, the normal of each vertex its direction. */
static void sphere(float r, int slices, int stacks)
{
    for (int i = 0; i < stacks; ++i) {
        float a0 = PI * ((float)i / stacks - 0.5f), a1 = PI * ((float)(i + 1) / stacks - 0.5f);
        glBegin(GL_TRIANGLE_STRIP);
        for (int j = 0; j <= slices; ++j) {
            float b = 2.0f * PI * (float)j / slices;
            float x1 = cosf(a1) * cosf(b), y1 = sinf(a1), z1 = cosf(a1) * sinf(b);
            float x0 = cosf(a0) * cosf(b), y0 = sinf(a0), z0 = cosf(a0) * sinf(b);
            glNormal3f(x1, y1, z1);
            glVertex3f(r * x1, r * y1, r * z1);
            glNormal3f(x0, y0, z0);
            glVertex3f(r * x0, r * y0, r * z0);
        }
        glEnd();
    }
}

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
    glutSwapBuffers();
    if (++frames == 2)
        glutLeaveMainLoop();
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

static void idle(void)
{
    glutPostRedisplay();
}

int main(int argc, char **argv)
{
    const GLfloat white[] = {1.0f, 1.0f, 1.0f, 1.0f};
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glutInitWindowSize(128, 128);
    glutCreateWindow("movelight");
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glShadeModel(GL_SMOOTH);
    glMaterialfv(GL_FRONT, GL_SPECULAR, white);
    glMaterialf(GL_FRONT, GL_SHININESS, 40.0f);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_DEPTH_TEST);
    glutDisplayFunc(display);
    glutReshapeFunc(reshape);
    glutIdleFunc(idle);
    glutMainLoop();
    return 0;
}
